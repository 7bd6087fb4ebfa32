#pragma once
// Running the example apps from tests: a command line with stdout and stderr captured, or an
// argument vector run without a shell (any bytes in a path, a file-size limit, a working folder),
// scratch folders, a simulated paper-sliding demonstration (hudor-make-demo), and a user's files
// planted around an app's outputs and checked byte for byte afterwards (UserFiles).

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

extern char** environ;

namespace hudor::test::apps {

namespace fs = std::filesystem;

struct Run {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// "" when the two texts are the same, else where they first differ, in a line a failed CHECK can
// print (a whole checkpoint in a CHECK's expansion would bury the log): the byte, its line, up to
// 60 bytes of each from there (unprintable bytes as '.') and both sizes.
inline std::string first_difference(const std::string& a, const std::string& b) {
  if (a == b) return "";
  std::size_t at = 0;
  while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
  const auto line = 1 + std::count(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  const auto excerpt = [at](const std::string& s) {
    std::string e = s.substr(std::min(at, s.size()), 60);
    for (char& c : e)
      if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '.';
    return "'" + e + "'";
  };
  return "first differ at byte " + std::to_string(at) + " (line " + std::to_string(line) + "): " + excerpt(a) + " vs " + excerpt(b) + "; sizes " +
         std::to_string(a.size()) + " and " + std::to_string(b.size());
}

inline fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("hudor_test_apps_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs the command line (arguments already quoted) with stdout and stderr captured in files.
inline Run run(const std::string& command_line, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const int status = std::system((command_line + " > '" + out.string() + "' 2> '" + err.string() + "'").c_str());
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

// Single-quoted for the shell (the paths used here hold no quote).
inline std::string quoted(const fs::path& p) {
  std::ostringstream s;
  s << '\'' << p.string() << '\'';
  return s.str();
}

#ifdef HUDOR_MAKE_DEMO_EXE  // the tests that run hudor-make-demo
// A paper-sliding demonstration (seed 0) written under scratch/demo.
inline fs::path make_demo(const fs::path& scratch) {
  const fs::path demo = scratch / "demo";
  const Run r = run(quoted(HUDOR_MAKE_DEMO_EXE) + " --task paper_sliding --seed 0 --out " + quoted(demo), scratch);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return demo;
}
#endif

inline bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; }

/// How run_argv runs an app: in folder cwd (empty: the test's), with at most file_size_bytes
/// per file written (RLIMIT_FSIZE, `ulimit -f`; the signal it raises left at its default, so an
/// app that does not ignore it dies of it), with env ("NAME=value") added to the environment.
struct RunOptions {
  fs::path cwd;
  std::optional<rlim_t> file_size_bytes;
  std::vector<std::string> env;
};

/// Runs argv (argv[0] the executable's path) without a shell: fork and execve, so any byte of an
/// argument reaches the app as it is. stdout and stderr are captured in scratch.
inline Run run_argv(const std::vector<std::string>& argv, const fs::path& scratch, const RunOptions& options = {}) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  std::vector<std::string> args(argv), vars(options.env);
  for (char** e = environ; *e != nullptr; ++e) vars.emplace_back(*e);
  std::vector<char*> arg_pointers, env_pointers;
  for (std::string& a : args) arg_pointers.push_back(a.data());
  for (std::string& v : vars) env_pointers.push_back(v.data());
  arg_pointers.push_back(nullptr);
  env_pointers.push_back(nullptr);
  const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  REQUIRE(out_fd >= 0);
  REQUIRE(err_fd >= 0);
  const pid_t pid = ::fork();
  if (pid == 0) {  // only async-signal-safe calls until execve
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    if (!options.cwd.empty() && ::chdir(options.cwd.c_str()) != 0) ::_exit(126);
    if (options.file_size_bytes) {
      const rlimit limit{*options.file_size_bytes, *options.file_size_bytes};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    ::execve(arg_pointers[0], arg_pointers.data(), env_pointers.data());
    ::_exit(127);
  }
  ::close(out_fd);
  ::close(err_fd);
  int status = 0;
  ::waitpid(pid, &status, 0);
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (WIFSIGNALED(status)) r.err = "(killed by signal " + std::to_string(WTERMSIG(status)) + ") ";
  r.out = read_text(out);
  r.err += read_text(err);
  return r;
}

/// A pid no process has: a child's that has exited and been reaped.
inline pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

/// A user's files around an app's outputs, named as temporaries might be (*.tmp-*: a trip's
/// photos, a dated report, the project's own former temporary pattern with a pid no process has,
/// the form of its temporary folders without their marker), planted beside or inside an output
/// folder and checked byte for byte afterwards: nothing of a user's may be touched.
class UserFiles {
 public:
  /// Plants the files in dir (created when missing).
  void plant(const fs::path& dir) {
    fs::create_directories(dir / "photos.tmp-2023-trip");
    const std::string dead = std::to_string(dead_pid());
    add(dir / "photos.tmp-2023-trip" / "beach.jpg", "the user's photo of " + dir.filename().string());
    add(dir / "report.tmp-2024-05.txt", "the user's report\n");
    add(dir / ("notes.tmp-" + dead + "-0.txt"), "named like the former temporaries, a pid no process has\n");
    fs::create_directories(dir / ("draft.tmp-" + dead + "-1"));
    add(dir / ("draft.tmp-" + dead + "-1") / "draft.md", "a folder named like a former staging folder\n");
    fs::create_directories(dir / "mine.hudor-train.0123456789abcdef.tmp");
    add(dir / "mine.hudor-train.0123456789abcdef.tmp" / "keep.txt", "the form of a temporary folder, no marker\n");
  }
  /// Every planted file is there with its bytes (CHECKs, naming the file).
  void check() const {
    for (const auto& [file, bytes] : files_) {
      INFO("the user's file " << file);
      CHECK(read_text(file) == bytes);
    }
  }

 private:
  void add(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary) << bytes;
    files_.emplace_back(file, bytes);
  }
  std::vector<std::pair<fs::path, std::string>> files_;
};


}  // namespace hudor::test::apps
