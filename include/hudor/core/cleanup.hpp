#pragma once
// What a process leaves behind when an error or a signal ends it: nothing of its own scratch.
// CleanupRegistration names a path (a temporary file, a scratch folder) to remove if SIGINT or SIGTERM
// ends the process; ScratchDirectory is a private temporary folder removed by its destructor (an
// error unwinding) and by such a signal. handle_stop_signals() decides what a signal does: a run
// with safe points (a training or an evaluation) is asked to stop at the next one (stop_requested(),
// a second signal ends it at once); any other process removes its registered paths and exits with
// 128 + the signal's number. A file-size limit (SIGXFSZ, `ulimit -f`) is ignored there too, so
// that a write beyond it fails with EFBIG and is reported naming the file instead of killing the
// process. app_name() is the running app's name, which the temporaries it makes carry
// (core/files.hpp). POSIX and the standard library only.

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cerrno>
#include <cstring>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "hudor/core/error.hpp"

namespace hudor {

namespace internal {

struct CleanupState {
  std::mutex mutex;
  std::string app = "hudor";
  std::vector<std::pair<long, std::filesystem::path>> paths;
  long next_id = 1;
  std::atomic<int> stop_signal{0};
  std::atomic<bool> safe_points{false};
  std::atomic<bool> installed{false};
};

inline CleanupState& cleanup_state() {
  static CleanupState* state = new CleanupState;  // never destroyed: a signal may arrive during exit
  return *state;
}

/// Removes every registered path (the signal watcher's last act before the process exits).
inline void remove_registered_paths() {
  CleanupState& s = cleanup_state();
  const std::lock_guard lock(s.mutex);
  for (const auto& [id, path] : s.paths) {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
}

}  // namespace internal

/// Names the running app ("hudor-train"): lower-case letters, digits and '-' only, anything else
/// is replaced by '-'; an empty name keeps "hudor". The temporaries it makes carry the name.
inline void set_app_name(const std::string& name) {
  if (name.empty()) return;
  std::string clean;
  for (const char c : name) clean += (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' ? c : '-';
  internal::CleanupState& s = internal::cleanup_state();
  const std::lock_guard lock(s.mutex);
  s.app = clean.substr(0, 40);
}

/// The running app's name (set_app_name; "hudor" when never set).
[[nodiscard]] inline std::string app_name() {
  internal::CleanupState& s = internal::cleanup_state();
  const std::lock_guard lock(s.mutex);
  return s.app;
}

/// While alive, path is removed if SIGINT or SIGTERM ends the process (see handle_stop_signals).
class CleanupRegistration {
 public:
  CleanupRegistration() = default;
  explicit CleanupRegistration(std::filesystem::path path) {
    internal::CleanupState& s = internal::cleanup_state();
    const std::lock_guard lock(s.mutex);
    id_ = s.next_id++;
    s.paths.emplace_back(id_, std::move(path));
  }
  CleanupRegistration(CleanupRegistration&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
  CleanupRegistration& operator=(CleanupRegistration&& other) noexcept {
    if (this != &other) {
      release();
      id_ = std::exchange(other.id_, 0);
    }
    return *this;
  }
  CleanupRegistration(const CleanupRegistration&) = delete;
  CleanupRegistration& operator=(const CleanupRegistration&) = delete;
  ~CleanupRegistration() { release(); }

 private:
  void release() {
    if (id_ == 0) return;
    internal::CleanupState& s = internal::cleanup_state();
    const std::lock_guard lock(s.mutex);
    std::erase_if(s.paths, [&](const auto& entry) { return entry.first == id_; });
    id_ = 0;
  }
  long id_ = 0;
};

/// A private folder under the system's temporary directory ($TMPDIR), named prefix-<pid>-XXXXXX;
/// removed with its contents by the destructor and when a signal ends the process.
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& prefix) {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::temp_directory_path(ec);
    if (ec) throw FileError(prefix + ": no temporary directory: " + ec.message());
    std::string pattern = (base / (prefix + "-" + std::to_string(::getpid()) + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr)
      throw FileError(pattern + ": cannot create a scratch folder (" + std::strerror(errno) + "; is $TMPDIR writable?)");
    path_ = pattern;
    registration_ = CleanupRegistration(path_);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  ~ScratchDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  CleanupRegistration registration_;
};

namespace internal {

/// The write end of the pipe the signal handler reports to (-1 before handle_stop_signals).
inline std::atomic<int> signal_pipe{-1};

/// SIGINT/SIGTERM arriving at a thread that does not block them (one a library started before
/// main, e.g. OpenBLAS's pool, which no sigmask set in main reaches): handed to the watcher
/// through the pipe, the only async-signal-safe way out.
inline void forward_stop_signal(int sig) {
  const int saved = errno;
  const unsigned char byte = static_cast<unsigned char>(sig);
  if (const int fd = signal_pipe.load(); fd >= 0) static_cast<void>(::write(fd, &byte, 1));
  errno = saved;
}

}  // namespace internal

/// Takes SIGINT and SIGTERM away from their default (killing the process with its scratch left
/// behind). Call it first thing in main: the signals are blocked in the calling thread (and so in
/// every thread started after it) but for a watcher thread; a handler, in whichever thread takes
/// the signal (the watcher, or a library's started before main), forwards it to the watcher
/// through a pipe. With safe_points,
/// the first signal only sets stop_requested() and the run stops itself at its next safe point; a
/// second one, or any signal without safe_points, removes the registered paths and exits with
/// status 128 + signal. SIGXFSZ is ignored: a write beyond the file-size limit fails (EFBIG) and its
/// writer reports it.
inline void handle_stop_signals(bool safe_points) {
  internal::CleanupState& s = internal::cleanup_state();
  s.safe_points = safe_points;
  if (s.installed.exchange(true)) return;
  std::signal(SIGXFSZ, SIG_IGN);  // a write beyond `ulimit -f` then fails with EFBIG, named by the writer
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(std::string("handle_stop_signals: cannot create a pipe: ") + std::strerror(errno));
  internal::signal_pipe.store(fds[1]);
  struct sigaction action {};
  action.sa_handler = internal::forward_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set, read_fd = fds[0]] {
    internal::CleanupState& state = internal::cleanup_state();
    const auto act = [&](int sig) {
      const int previous = state.stop_signal.exchange(sig);
      if (state.safe_points && previous == 0) {
        static constexpr char note[] = "\nstop requested: ending at the next safe point (signal again to stop now)\n";
        static_cast<void>(::write(STDERR_FILENO, note, sizeof note - 1));
        return;
      }
      internal::remove_registered_paths();
      std::_Exit(128 + sig);
    };
    // The watcher takes the signals itself (the handler then runs here, or in a library's thread
    // that never blocked them) and reads what the handler forwarded.
    pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
    while (true) {
      unsigned char byte = 0;
      const ssize_t n = ::read(read_fd, &byte, 1);
      if (n == 1) act(byte);
      else if (n < 0 && errno == EINTR) continue;
      else return;
    }
  }).detach();
}

/// The signal that asked a run with safe points to stop (0: none yet).
[[nodiscard]] inline int stop_signal() { return internal::cleanup_state().stop_signal.load(); }
[[nodiscard]] inline bool stop_requested() { return stop_signal() != 0; }

}  // namespace hudor
