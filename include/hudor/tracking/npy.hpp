#pragma once
// NumPy .npy files (format versions 1.0, 2.0 and 3.0), so that point tracks computed by CoTracker
// or any Python tracker come in, and ours go out, without Python. Only the dtypes tracks need are
// read (float32, float64, bool, uint8), in either byte order; everything else is refused with the
// file, the field and the value, never guessed.

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "hudor/core/files.hpp"
#include "hudor/tracking/error.hpp"

namespace hudor::tracking::npy {

/// The element types a tracks file may hold.
enum class DType { float32, float64, boolean, uint8 };

/// Bytes per element.
[[nodiscard]] constexpr std::size_t item_size(DType dtype) {
  return dtype == DType::float64 ? 8 : dtype == DType::float32 ? 4 : 1;
}

/// NumPy's name of the dtype ("float32", "bool", ...).
[[nodiscard]] constexpr std::string_view dtype_name(DType dtype) {
  switch (dtype) {
    case DType::float32: return "float32";
    case DType::float64: return "float64";
    case DType::boolean: return "bool";
    case DType::uint8: return "uint8";
  }
  return "?";
}

/// A shape printed as NumPy prints it: "(2, 3)", "(5,)", "()".
[[nodiscard]] inline std::string shape_string(const std::vector<std::int64_t>& shape) {
  std::string out = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(shape[i]);
  }
  if (shape.size() == 1) out += ",";
  return out + ")";
}

/// An n-dimensional array as stored in a .npy file: C order, host byte order.
struct Array {
  DType dtype = DType::float64;
  std::vector<std::int64_t> shape;
  std::vector<unsigned char> data;

  /// Number of elements (the product of the shape; 1 for a 0-d array).
  [[nodiscard]] std::int64_t size() const {
    if (std::find(shape.begin(), shape.end(), 0) != shape.end()) return 0;
    std::int64_t n = 1;
    for (const auto d : shape) n = d > 0 && n > std::numeric_limits<std::int64_t>::max() / d ? std::numeric_limits<std::int64_t>::max() : n * d;
    return n;  // saturated: no array that large exists in memory
  }
  /// Element i converted to double (C order index).
  [[nodiscard]] double value(std::int64_t i) const {
    const auto* p = data.data() + static_cast<std::size_t>(i) * item_size(dtype);
    switch (dtype) {
      case DType::float32: {
        float f;
        std::memcpy(&f, p, sizeof f);
        return f;
      }
      case DType::float64: {
        double d;
        std::memcpy(&d, p, sizeof d);
        return d;
      }
      case DType::boolean:
      case DType::uint8: return *p;
    }
    return 0.0;
  }
};

namespace internal {

[[noreturn]] inline void fail(const std::filesystem::path& file, std::string_view field, const std::string& what) {
  std::string message = file.string() + ": ";
  if (!field.empty()) message += "field '" + std::string(field) + "': ";
  throw TrackingError(message + what);
}

// A reader of the Python dict literal NumPy writes as the header, e.g.
// {'descr': '<f4', 'fortran_order': False, 'shape': (1, 48, 100, 2), }
class HeaderParser {
 public:
  HeaderParser(const std::filesystem::path& file, std::string_view text) : file_(file), text_(text) {}

  struct Fields {
    std::string descr;
    bool fortran_order = false;
    std::vector<std::int64_t> shape;
  };

  Fields parse() {
    Fields fields;
    bool have_descr = false, have_fortran = false, have_shape = false;
    expect('{');
    while (true) {
      skip_space();
      if (peek() == '}') break;
      const std::string key = parse_string("header");
      expect(':');
      skip_space();
      if (key == "descr") {
        if (peek() != '\'' && peek() != '"')
          fail(file_, "descr", "expected a simple dtype string, got '" + rest(24) + "' (structured dtypes are not tracks)");
        fields.descr = parse_string("descr");
        have_descr = true;
      } else if (key == "fortran_order") {
        fields.fortran_order = parse_bool();
        have_fortran = true;
      } else if (key == "shape") {
        fields.shape = parse_shape();
        have_shape = true;
      } else {
        fail(file_, "header", "unexpected key '" + printable(key) + "'");
      }
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() == '}') break;
      fail(file_, "header", "expected ',' or '}' after the value of '" + printable(key) + "', got '" + rest(16) + "'");
    }
    ++pos_;
    skip_space();
    if (pos_ != text_.size()) fail(file_, "header", "text after the closing '}': '" + rest(16) + "'");
    if (!have_descr) fail(file_, "descr", "missing from the header");
    if (!have_fortran) fail(file_, "fortran_order", "missing from the header");
    if (!have_shape) fail(file_, "shape", "missing from the header");
    return fields;
  }

 private:
  [[nodiscard]] char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  [[nodiscard]] std::string rest(std::size_t n) const { return printable(text_.substr(std::min(pos_, text_.size())), n); }
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n' || text_[pos_] == '\t')) ++pos_;
  }
  void expect(char c) {
    skip_space();
    if (peek() != c) fail(file_, "header", std::string("expected '") + c + "', got '" + rest(16) + "'");
    ++pos_;
  }
  std::string parse_string(std::string_view field) {
    skip_space();
    const char quote = peek();
    if (quote != '\'' && quote != '"') fail(file_, field, "expected a quoted string, got '" + rest(16) + "'");
    const auto end = text_.find(quote, pos_ + 1);
    if (end == std::string_view::npos) fail(file_, field, "unterminated string");
    std::string s(text_.substr(pos_ + 1, end - pos_ - 1));
    pos_ = end + 1;
    return s;
  }
  bool parse_bool() {
    if (text_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (text_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    fail(file_, "fortran_order", "expected True or False, got '" + rest(16) + "'");
  }
  std::vector<std::int64_t> parse_shape() {
    if (peek() != '(') fail(file_, "shape", "expected a tuple, got '" + rest(16) + "'");
    ++pos_;
    std::vector<std::int64_t> shape;
    while (true) {
      skip_space();
      if (peek() == ')') break;
      if (peek() < '0' || peek() > '9') fail(file_, "shape", "expected a non-negative integer, got '" + rest(16) + "'");
      std::int64_t d = 0;
      while (peek() >= '0' && peek() <= '9') {
        if (d > (std::int64_t{1} << 40)) fail(file_, "shape", "dimension too large: '" + rest(24) + "'");
        d = d * 10 + (peek() - '0');
        ++pos_;
      }
      if (peek() == 'L') ++pos_;  // Python 2 long suffix
      shape.push_back(d);
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != ')') fail(file_, "shape", "expected ',' or ')', got '" + rest(16) + "'");
    }
    ++pos_;
    return shape;
  }

  const std::filesystem::path& file_;
  std::string_view text_;
  std::size_t pos_ = 0;
};

// Decodes a descr such as '<f4' or '|b1'; sets swap when the file's byte order is not the host's.
inline DType parse_descr(const std::filesystem::path& file, const std::string& descr, bool& swap) {
  const auto bad = [&](const std::string& why) -> DType {
    fail(file, "descr", "unsupported dtype '" + printable(descr) + "'" + why + " (expected float32, float64, bool or uint8)");
  };
  if (descr.size() != 3) return bad("");
  const char order = descr[0];
  const std::string code = descr.substr(1);
  DType dtype;
  if (code == "f4") dtype = DType::float32;
  else if (code == "f8") dtype = DType::float64;
  else if (code == "b1") dtype = DType::boolean;
  else if (code == "u1") dtype = DType::uint8;
  else return bad("");
  constexpr bool host_little = std::endian::native == std::endian::little;
  switch (order) {
    case '<': swap = !host_little; break;
    case '>': swap = host_little; break;
    case '=': swap = false; break;
    case '|':
      if (item_size(dtype) != 1) return bad(": byte order '|' is only valid for one-byte types");
      swap = false;
      break;
    default: return bad(": unknown byte order '" + std::string(1, order) + "'");
  }
  if (item_size(dtype) == 1) swap = false;
  return dtype;
}

inline std::uint32_t read_le(const unsigned char* p, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

}  // namespace internal

/// Reads a .npy file. Throws TrackingError naming the file and the field for a bad magic, an
/// unsupported version, dtype or Fortran order, a malformed header, or a truncated/oversized body.
[[nodiscard]] inline Array read(const std::filesystem::path& file) {
  using internal::fail;
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) fail(file, "", "is a directory, not a .npy file");
  if (const std::string problem = input_file_problem(file); !problem.empty()) fail(file, "", "cannot open for reading: it " + problem);
  const std::string text = read_file<TrackingError>(file);
  const std::vector<unsigned char> bytes(text.begin(), text.end());
  static constexpr unsigned char magic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (bytes.size() < 10) fail(file, "magic", "truncated: " + std::to_string(bytes.size()) + " bytes, shorter than a .npy preamble");
  if (!std::equal(std::begin(magic), std::end(magic), bytes.begin()))
    fail(file, "magic", "not a .npy file (it does not start with \\x93NUMPY)");
  const int major = bytes[6], minor = bytes[7];
  if (!((major == 1 || major == 2 || major == 3) && minor == 0))
    fail(file, "version", "unsupported format version " + std::to_string(major) + "." + std::to_string(minor) +
                              " (expected 1.0, 2.0 or 3.0)");
  const std::size_t length_bytes = major == 1 ? 2 : 4;
  const std::size_t header_start = 8 + length_bytes;
  if (bytes.size() < header_start) fail(file, "header", "truncated before the header length");
  const std::size_t header_len = internal::read_le(bytes.data() + 8, static_cast<int>(length_bytes));
  if (bytes.size() < header_start + header_len)
    fail(file, "header", "truncated: header of " + std::to_string(header_len) + " bytes, file has " +
                             std::to_string(bytes.size() - header_start) + " after the preamble");
  const std::string_view header(reinterpret_cast<const char*>(bytes.data() + header_start), header_len);
  const auto fields = internal::HeaderParser(file, header).parse();

  Array array;
  bool swap = false;
  array.dtype = internal::parse_descr(file, fields.descr, swap);
  if (fields.fortran_order && fields.shape.size() > 1)
    fail(file, "fortran_order", "True is not supported (save a C-ordered array: np.ascontiguousarray)");
  array.shape = fields.shape;

  const std::size_t data_start = header_start + header_len;
  const std::size_t available = bytes.size() - data_start;
  const std::size_t item = item_size(array.dtype);
  // The element count, saturated so that count * item cannot overflow.
  constexpr std::size_t cap = std::numeric_limits<std::size_t>::max() / 16;
  const bool empty = std::find(array.shape.begin(), array.shape.end(), 0) != array.shape.end();
  std::size_t count = empty ? 0 : 1;
  for (const auto d : array.shape) {
    if (empty) break;
    count = count > cap / static_cast<std::size_t>(d) ? cap : std::min(cap, count * static_cast<std::size_t>(d));
  }
  const std::size_t needed = count * item;
  if (available < needed)
    fail(file, "data", "truncated: shape " + shape_string(array.shape) + " of " + std::string(dtype_name(array.dtype)) +
                           " needs " + (count >= cap ? "more than " + std::to_string(available) : std::to_string(needed)) +
                           " bytes, file has " + std::to_string(available));
  if (available > needed)
    fail(file, "data", std::to_string(available - needed) + " bytes beyond the " + std::to_string(needed) +
                           " that shape " + shape_string(array.shape) + " of " +
                           std::string(dtype_name(array.dtype)) + " needs");
  array.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(data_start), bytes.end());
  if (swap) {
    for (std::size_t i = 0; i < count; ++i) std::reverse(array.data.begin() + i * item, array.data.begin() + (i + 1) * item);
  }
  return array;
}

/// Writes a C-ordered array in host byte order as a .npy file (version 1.0; 2.0 for huge headers).
inline void write(const std::filesystem::path& file, DType dtype, const std::vector<std::int64_t>& shape,
                  const void* data) {
  constexpr char order = std::endian::native == std::endian::little ? '<' : '>';
  std::string descr;
  switch (dtype) {
    case DType::float32: descr = std::string(1, order) + "f4"; break;
    case DType::float64: descr = std::string(1, order) + "f8"; break;
    case DType::boolean: descr = "|b1"; break;
    case DType::uint8: descr = "|u1"; break;
  }
  std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape_string(shape) + ", }";
  std::int64_t count = 1;
  for (const auto d : shape) {
    if (d < 0) internal::fail(file, "shape", "negative dimension in " + shape_string(shape));
    count *= d;
  }
  // NumPy pads the header with spaces and a newline so that the data starts on a 64-byte boundary.
  const bool v1 = header.size() + 1 + 10 <= 65535;
  const std::size_t preamble = v1 ? 10 : 12;
  const std::size_t padded = ((preamble + header.size() + 1 + 63) / 64) * 64 - preamble;
  header.append(padded - header.size() - 1, ' ');
  header += '\n';

  std::string bytes = {'\x93', 'N', 'U', 'M', 'P', 'Y', static_cast<char>(v1 ? 1 : 2), 0};
  const std::size_t n = header.size();
  for (std::size_t i = 0; i < (v1 ? 2u : 4u); ++i) bytes += static_cast<char>((n >> (8 * i)) & 0xff);
  bytes += header;
  bytes.append(static_cast<const char*>(data), static_cast<std::size_t>(count) * item_size(dtype));
  write_file_atomically<TrackingError>(file, bytes);  // a kill leaves the old file or the new one
}

}  // namespace hudor::tracking::npy
