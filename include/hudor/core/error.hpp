#pragma once
// The root of hudor's exceptions. Each module derives its own type from hudor::Error and throws
// it at the boundary where input enters (files, command lines, hardware), naming the file, the
// field and the offending value. Hot paths take validated input and never throw.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hudor {

namespace internal {

inline void append_escaped(std::string& out, unsigned char c) {
  static constexpr char hex[] = "0123456789abcdef";
  out += "\\x";
  out += hex[c >> 4];
  out += hex[c & 0xf];
}

}  // namespace internal

/// A library's multi-line message (MuJoCo's, OpenCV's, tinyxml2's) as one line: its lines joined
/// with "; ", carriage returns and trailing white space dropped. Call it where such text enters a
/// message: Error escapes any newline left as \x0a.
[[nodiscard]] inline std::string join_lines(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.remove_suffix(1);
  std::string out;
  for (const char c : text) {
    if (c == '\n') out += "; ";
    else if (c != '\r') out += c;
  }
  return out;
}

/// Control bytes (a newline, a tab, ...) written as \xNN: what an error message quotes from a file
/// stays on one line.
[[nodiscard]] inline std::string escape_control(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) internal::append_escaped(out, c);
    else out += ch;
  }
  return out;
}

/// Its message is always one line (control bytes quoted from a file are escaped).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(escape_control(what)) {}
  explicit Error(const char* what) : Error(std::string(what)) {}
};

/// The core's own: a file or folder that cannot be read, written, renamed or removed.
class FileError : public Error {
 public:
  using Error::Error;
};

/// A piece of a file's content fit for an error message: printable ASCII kept, any other byte
/// (a newline, a control or non-ASCII byte) written as \xNN, cut after max_chars with "...".
[[nodiscard]] inline std::string printable(std::string_view text, std::size_t max_chars = 40) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max_chars; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
    else internal::append_escaped(out, c);
  }
  if (text.size() > max_chars) out += "...";
  return out;
}

}  // namespace hudor
