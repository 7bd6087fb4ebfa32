#pragma once
// Other programs, started without a shell: posix_spawnp with an argument vector, so that nothing
// in an argument (a path holding $(...), backquotes, quotes, spaces or newlines) is ever
// interpreted; what a program reads comes from files or its arguments. POSIX only.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "hudor/core/error.hpp"

extern char** environ;

namespace hudor {

/// How a program ended: its exit status, or the signal that ended it.
struct ProgramEnding {
  int exit_code = -1;  ///< -1 when a signal ended it
  int signal = 0;
  [[nodiscard]] bool ok() const { return exit_code == 0; }
  [[nodiscard]] std::string describe() const {
    return exit_code >= 0 ? "exit status " + std::to_string(exit_code) : "ended by signal " + std::to_string(signal);
  }
};

/// Runs argv[0] (found in PATH) with the arguments argv, in folder cwd (empty: the current one),
/// its standard input and output /dev/null and its standard error the file err_file (created or
/// truncated; empty: /dev/null), and waits for it. The child starts with no blocked signals and
/// SIGINT, SIGTERM, SIGPIPE and SIGXFSZ at their defaults, whatever the caller's. Throws Error
/// naming the program when it cannot be started (not installed, not executable).
template <class Error = FileError>
ProgramEnding run_program(const std::vector<std::string>& argv, const std::filesystem::path& cwd = {},
                          const std::filesystem::path& err_file = {}) {
  if (argv.empty()) throw Error("run_program: no program given");
  std::vector<std::string> args(argv);
  std::vector<char*> pointers;
  for (std::string& a : args) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attributes;
  posix_spawn_file_actions_init(&actions);
  posix_spawnattr_init(&attributes);
  const std::string err = err_file.empty() ? std::string("/dev/null") : err_file.string();
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&actions, cwd.c_str());
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (const int sig : {SIGINT, SIGTERM, SIGPIPE, SIGXFSZ}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int started = ::posix_spawnp(&pid, pointers[0], &actions, &attributes, pointers.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (started != 0)
    throw Error(argv[0] + ": cannot start it (" + std::strerror(started) + (started == ENOENT ? ": is it installed and in PATH?" : "") + ")");
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw Error(argv[0] + ": cannot wait for it (" + std::strerror(errno) + ")");
  }
  ProgramEnding ending;
  if (WIFEXITED(status)) ending.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) ending.signal = WTERMSIG(status);
  return ending;
}

}  // namespace hudor
