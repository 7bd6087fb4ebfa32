#pragma once
// A long run's status line (issue 27): on a terminal one line redrawn in place ("\r", the line,
// erase to the end of the line); anywhere else (CI, a pipe, a log file) plain lines appended,
// one every `every` updates and the last, so that a log stays short and no line is ever cut.
// Messages of their own (a validation, a refusal) go above the status line. Each call writes its
// text with one insertion, so runs that share a terminal or a log file never cut each other's line
// (std::cerr is unbuffered: a line written piece by piece interleaves with another process's).

#include <unistd.h>

#include <cstdio>
#include <ostream>
#include <string>

namespace hudor {

/// Whether the stream's file descriptor (STDERR_FILENO, STDOUT_FILENO) is a terminal.
[[nodiscard]] inline bool is_terminal(int fd) { return ::isatty(fd) == 1; }

class StatusLine {
 public:
  /// terminal: redraw in place; every (>= 1): off a terminal, append every every-th update.
  StatusLine(std::ostream& out, bool terminal, int every) : out_(out), terminal_(terminal), every_(every < 1 ? 1 : every) {}
  StatusLine(const StatusLine&) = delete;
  StatusLine& operator=(const StatusLine&) = delete;
  ~StatusLine() { finish(); }

  /// The run's state now (one line, no newline). last: the run's last update (always shown).
  void update(const std::string& line, bool last = false) {
    ++updates_;
    if (terminal_) {
      out_ << ('\r' + line + "\x1b[K") << std::flush;
      shown_ = line;
      if (last) finish();
    } else if (last || updates_ == 1 || updates_ % every_ == 0) {
      out_ << (line + '\n') << std::flush;
    }
  }

  /// A line of its own (newline included), kept above the status line on a terminal.
  void message(const std::string& text) {
    if (terminal_ && !shown_.empty()) out_ << ("\r\x1b[K" + text + '\r' + shown_ + "\x1b[K") << std::flush;
    else out_ << text << std::flush;
  }

  /// Ends an in-place line with its newline (what follows starts on a line of its own).
  void finish() {
    if (terminal_ && !shown_.empty()) out_ << '\n' << std::flush;
    shown_.clear();
  }

 private:
  std::ostream& out_;
  bool terminal_;
  int every_;
  long updates_ = 0;
  std::string shown_;  ///< the line drawn in place, until a newline ends it
};

}  // namespace hudor
