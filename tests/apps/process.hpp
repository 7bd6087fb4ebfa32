#pragma once
// Apps as child processes the tests can signal: started through /bin/sh -c "exec ..." (so the pid is
// the app's), with stdout and stderr in files, an environment variable or two, waited for with a
// deadline.

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "app_test_support.hpp"

extern char** environ;

namespace hudor::test::apps {

struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

/// How a child ended: its exit status, or the signal that killed it.
struct Ending {
  int exit_code = -1;  ///< -1 when killed by a signal
  int signal = 0;
  std::string out, err;
};

/// How the child ended, in words: "exit code N" or "killed by signal S (its name)".
inline std::string ended_how(const Ending& e) {
  if (e.signal != 0) return "killed by signal " + std::to_string(e.signal) + " (" + ::strsignal(e.signal) + ")";
  return "exit code " + std::to_string(e.exit_code);
}

/// Starts command_line (arguments already quoted) with `env` ("NAME=value") added to the environment.
inline Child spawn(const std::string& command_line, const fs::path& scratch, const std::string& tag,
                   const std::vector<std::string>& env = {}) {
  Child c;
  c.out = scratch / (tag + ".out");
  c.err = scratch / (tag + ".err");
  const std::string shell = "exec " + command_line + " > '" + c.out.string() + "' 2> '" + c.err.string() + "'";
  // env's variables replace the test's own of the same name (a duplicate would reach mpirun's
  // ranks in either order: scripts/test.sh --sanitize exports LSAN_OPTIONS, and the MPI tests set
  // their own).
  std::vector<std::string> vars(env);
  const auto named_in_env = [&env](const char* var) {
    const std::string_view v(var);
    const std::string_view name = v.substr(0, v.find('='));
    return std::any_of(env.begin(), env.end(), [name](const std::string& e) { return std::string_view(e).substr(0, e.find('=')) == name; });
  };
  for (char** e = environ; *e != nullptr; ++e)
    if (!named_in_env(*e)) vars.emplace_back(*e);
  std::vector<char*> envp;
  for (std::string& v : vars) envp.push_back(v.data());
  envp.push_back(nullptr);
  std::string sh = "/bin/sh", dash_c = "-c", cmd = shell;
  char* argv[] = {sh.data(), dash_c.data(), cmd.data(), nullptr};
  REQUIRE(::posix_spawn(&c.pid, "/bin/sh", nullptr, nullptr, argv, envp.data()) == 0);
  return c;
}

/// Waits for the child (at most timeout; then it is killed and the test fails).
inline Ending wait_for(const Child& c, std::chrono::seconds timeout = std::chrono::seconds(300)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (::waitpid(c.pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(c.pid, SIGKILL);
      ::waitpid(c.pid, &status, 0);
      FAIL("the child did not end within " << timeout.count() << " s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Ending e;
  if (WIFEXITED(status)) e.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) e.signal = WTERMSIG(status);
  e.out = read_text(c.out);
  e.err = read_text(c.err);
  return e;
}

/// Whether the child has ended (without reaping it).
inline bool running(const Child& c) {
  siginfo_t info{};
  return ::waitid(P_PID, static_cast<id_t>(c.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
}

/// Waits until predicate() holds or the child ended; true if it holds.
template <class Predicate>
bool wait_until(const Child& c, Predicate&& predicate, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    if (!running(c)) return predicate();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

/// The lines of a text file.
inline std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// The entries of a folder (names), empty if it does not exist.
inline std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) names.push_back(it->path().filename().string());
  return names;
}

}  // namespace hudor::test::apps
