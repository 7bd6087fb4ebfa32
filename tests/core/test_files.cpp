// The core's output files: atomic replacement, append-only logs, staged folders, the removal of
// what killed processes left (and nothing of a user's), one writer per folder, inputs that must be
// regular files and may not be outputs, content hashes, scratch folders that do not outlive their
// owner, programs started without a shell, PNG files checked before decoding.

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor/core/png.hpp"
#include "hudor/core/process.hpp"
#include "hudor_test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::string text_of(const fs::path& file) { return hudor::test::file_bytes(file); }

int files_in(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

std::vector<std::string> entries_of(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// A pid that is not running: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

}  // namespace

TEST_CASE("an atomic write replaces the file and leaves no temporary beside it") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_atomic");
  hudor::write_file_atomically(dir / "a.txt", "first\n");
  hudor::write_file_atomically(dir / "a.txt", "second\n");
  CHECK(text_of(dir / "a.txt") == "second\n");
  CHECK(files_in(dir) == 1);
  fs::remove_all(dir);
}

TEST_CASE("a writer that fails leaves the old file as it was and no temporary") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_failed_writer");
  hudor::write_file_atomically(dir / "plot.png", "old");
  CHECK_THROWS_WITH(hudor::write_atomically(dir / "plot.png",
                                            [](const fs::path& tmp) {
                                              std::ofstream(tmp) << "half";
                                              throw hudor::FileError("the plotting tool failed");
                                            }),
                    Catch::Contains("the plotting tool failed"));
  CHECK(text_of(dir / "plot.png") == "old");
  CHECK(files_in(dir) == 1);
  // A writer that writes nothing is an error too, naming the file.
  CHECK_THROWS_WITH(hudor::write_atomically(dir / "plot.png", [](const fs::path&) {}), Catch::Contains("plot.png"));
  CHECK(text_of(dir / "plot.png") == "old");
  fs::remove_all(dir);
}

TEST_CASE("writing below a regular file or onto a folder is refused naming both") {
  const fs::path dir = hudor::test::process_scratch_dir("core_below_file");
  std::ofstream(dir / "plain") << "x";
  fs::create_directories(dir / "folder");
  CHECK_THROWS_WITH(hudor::write_file_atomically(dir / "plain" / "out.csv", "x"),
                    Catch::Contains("out.csv") && Catch::Contains("is a file, not a folder"));
  CHECK_THROWS_WITH(hudor::write_file_atomically(dir / "folder", "x"), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(hudor::create_folder(dir / "plain" / "sub", "--out"), Catch::Contains("--out") && Catch::Contains("plain"));
  fs::remove_all(dir);
}

TEST_CASE("reading a folder where a file is expected names the file") {
  const fs::path dir = hudor::test::process_scratch_dir("core_read_dir");
  CHECK_THROWS_WITH(hudor::read_file(dir), Catch::Contains(dir.string()) && Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(hudor::read_file(dir / "absent"), Catch::Contains("absent") && Catch::Contains("cannot open"));
  fs::remove_all(dir);
}

TEST_CASE("an append-only log keeps every line appended before it is closed") {
  const fs::path dir = hudor::test::process_scratch_dir("core_append");
  fs::remove(dir / "log.csv");
  {
    hudor::AppendFile log(dir / "log.csv");
    log.append("a,1\n");
    log.sync();
  }
  hudor::AppendFile again(dir / "log.csv");
  again.append("b,2\n");
  CHECK(text_of(dir / "log.csv") == "a,1\nb,2\n");
  fs::remove_all(dir);
}

TEST_CASE("a staged folder appears whole at commit and refuses a non-empty target unless replacing") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_staged");
  {
    hudor::StagedDirectory staged(dir / "demo", false, "--out");
    std::ofstream(staged.path() / "a.txt") << "new";
    CHECK(entries_of(dir / "demo") == std::vector<std::string>{"hudor.lock"});  // locked, nothing else in it until the commit
    staged.commit();
  }
  CHECK(entries_of(dir / "demo") == std::vector<std::string>{"a.txt"});
  CHECK(text_of(dir / "demo" / "a.txt") == "new");
  CHECK_THROWS_WITH(hudor::StagedDirectory(dir / "demo", false, "--out"), Catch::Contains("--force") && Catch::Contains("demo"));
  {
    hudor::StagedDirectory staged(dir / "demo", true, "--out");
    std::ofstream(staged.path() / "b.txt") << "newer";
    staged.commit();
  }
  CHECK_FALSE(fs::exists(dir / "demo" / "a.txt"));  // no stale file of the old folder
  CHECK(text_of(dir / "demo" / "b.txt") == "newer");
  CHECK(files_in(dir) == 1);
  fs::remove_all(dir);
}

TEST_CASE("a staged folder that is never committed leaves nothing behind") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_staged_error");
  try {
    hudor::StagedDirectory staged(dir / "demo", false, "--out");
    std::ofstream(staged.path() / "a.txt") << "half";
    throw std::runtime_error("the simulation failed");
  } catch (const std::runtime_error&) {
  }
  CHECK(files_in(dir) == 0);
  fs::remove_all(dir);
}

TEST_CASE("only hudor's own temporaries whose owner is gone are removed: a user's .tmp- names, forged ones and a live process's stay") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_stale");
  // A temporary its owner left behind: a child process makes one and ends without removing it.
  const pid_t child = ::fork();
  if (child == 0) {
    hudor::set_app_name("hudor-test");
    auto* left = new hudor::TemporaryFolder(dir, "checkpoint.bin");
    std::ofstream(left->path() / "checkpoint.bin") << "half";
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(files_in(dir) == 1);
  const fs::path left = fs::directory_iterator(dir)->path();
  const hudor::TemporaryFolder mine(dir, "log.csv");  // a live process's
  // What a user has, and what only looks like a temporary.
  const std::string dead = std::to_string(dead_pid());
  fs::create_directories(dir / "photos.tmp-2023-trip");
  std::ofstream(dir / "photos.tmp-2023-trip" / "a.jpg") << "a photo";
  std::ofstream(dir / "report.tmp-2024-05.txt") << "a report";
  std::ofstream(dir / ("checkpoint.tmp-" + dead + "-0.bin")) << "the old form of name, now a user's file";
  fs::create_directories(dir / "notes.hudor-train.0123456789abcdef.tmp");  // the form, no marker
  std::ofstream(dir / "notes.hudor-train.0123456789abcdef.tmp" / "notes.txt") << "a user's notes";
  fs::create_directories(dir / "copy.hudor-train.fedcba9876543210.tmp");  // a marker copied from another folder
  fs::copy_file(left / "hudor-temporary", dir / "copy.hudor-train.fedcba9876543210.tmp" / "hudor-temporary");
  fs::create_directory_symlink(left, dir / "link.hudor-train.00000000000000aa.tmp");  // a link to a stale one
  CHECK(hudor::remove_stale_temporaries(dir) == 1);
  CHECK_FALSE(fs::exists(left));
  CHECK(fs::exists(mine.path() / "hudor-temporary"));
  CHECK(text_of(dir / "photos.tmp-2023-trip" / "a.jpg") == "a photo");
  CHECK(text_of(dir / "report.tmp-2024-05.txt") == "a report");
  CHECK(fs::exists(dir / ("checkpoint.tmp-" + dead + "-0.bin")));
  CHECK(text_of(dir / "notes.hudor-train.0123456789abcdef.tmp" / "notes.txt") == "a user's notes");
  CHECK(fs::exists(dir / "copy.hudor-train.fedcba9876543210.tmp" / "hudor-temporary"));
  CHECK(fs::is_symlink(dir / "link.hudor-train.00000000000000aa.tmp"));
  CHECK(files_in(dir) == 7);
  fs::remove_all(dir);
}

TEST_CASE("a temporary folder carries the app's name, a random suffix and a locked marker that names it") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_temporary_name");
  hudor::set_app_name("hudor-test");
  fs::path where;
  {
    const hudor::TemporaryFolder a(dir, "reward.png"), b(dir, "reward.png");
    where = a.path();
    const std::string name = a.path().filename().string();
    CHECK(name.starts_with("reward.png.hudor-test."));
    CHECK(name.ends_with(".tmp"));
    CHECK(name.size() == std::string("reward.png.hudor-test.").size() + 16 + 4);
    CHECK(a.path() != b.path());
    const std::string marker = text_of(a.path() / "hudor-temporary");
    CHECK(marker.find("folder " + name + "\n") != std::string::npos);
    CHECK(marker.find("pid " + std::to_string(::getpid()) + "\n") != std::string::npos);
    CHECK(hudor::remove_stale_temporaries(dir) == 0);  // both owners alive
  }
  CHECK_FALSE(fs::exists(where));
  CHECK(files_in(dir) == 0);
  hudor::set_app_name("hudor");
  fs::remove_all(dir);
}

TEST_CASE("one writer per folder: a second lock is refused naming the holder's pid, and a killed holder's lock is taken over") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_lock");
  int ready[2], release[2];
  REQUIRE(::pipe(ready) == 0);
  REQUIRE(::pipe(release) == 0);
  const pid_t holder = ::fork();
  if (holder == 0) {
    hudor::set_app_name("hudor-holder");
    const hudor::FolderLock lock(dir / "run", "--out");
    char c = 1;
    static_cast<void>(::write(ready[1], &c, 1));
    static_cast<void>(::read(release[0], &c, 1));  // held until the parent kills it
    ::_exit(0);
  }
  char c = 0;
  REQUIRE(::read(ready[0], &c, 1) == 1);
  CHECK_THROWS_WITH(hudor::FolderLock(dir / "run", "--out"),
                    Catch::Contains("--out '" + (dir / "run").string() + "' is in use by hudor-holder (pid " + std::to_string(holder) + ")"));
  ::kill(holder, SIGKILL);  // the kernel drops its lock; its lock file stays
  int status = 0;
  ::waitpid(holder, &status, 0);
  CHECK(fs::exists(dir / "run" / "hudor.lock"));
  {
    const hudor::FolderLock lock(dir / "run", "--out");
    CHECK(text_of(lock.file()).find("pid " + std::to_string(::getpid())) != std::string::npos);
  }
  CHECK_FALSE(fs::exists(dir / "run" / "hudor.lock"));  // released: removed
  // A lock that made its folder removes it again when nothing else came into it.
  { const hudor::FolderLock lock(dir / "fresh", "--out"); }
  CHECK_FALSE(fs::exists(dir / "fresh"));
  // A user's file of that name is not taken for a lock, nor written over.
  fs::create_directories(dir / "user");
  std::ofstream(dir / "user" / "hudor.lock") << "my notes";
  CHECK_THROWS_WITH(hudor::FolderLock(dir / "user", "--out"), Catch::Contains("not a hudor lock file"));
  CHECK(text_of(dir / "user" / "hudor.lock") == "my notes");
  for (const int fd : {ready[0], ready[1], release[0], release[1]}) ::close(fd);
  fs::remove_all(dir);
}

TEST_CASE("a staged folder named with a trailing slash or through a symbolic link is written where the name points") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_staged_names");
  {
    hudor::StagedDirectory staged(fs::path((dir / "demo").string() + "/"), false, "--out");
    std::ofstream(staged.path() / "a.txt") << "new";
    staged.commit();
  }
  CHECK(text_of(dir / "demo" / "a.txt") == "new");
  fs::create_directories(dir / "real");
  fs::create_directory_symlink("real", dir / "link");
  {
    hudor::StagedDirectory staged(dir / "link", false, "--out");
    std::ofstream(staged.path() / "b.txt") << "through the link";
    staged.commit();
  }
  CHECK(fs::is_symlink(dir / "link"));  // the link kept, the folder it points to written
  CHECK(text_of(dir / "real" / "b.txt") == "through the link");
  fs::remove_all(dir);
}

TEST_CASE("an atomic write through a symbolic link replaces the file it points to and keeps the link") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_write_link");
  hudor::write_file_atomically(dir / "target.csv", "old\n");
  fs::create_symlink("target.csv", dir / "link.csv");
  hudor::write_file_atomically(dir / "link.csv", "new\n");
  CHECK(fs::is_symlink(dir / "link.csv"));
  CHECK(text_of(dir / "target.csv") == "new\n");
  CHECK(files_in(dir) == 2);
  fs::remove_all(dir);
}

TEST_CASE("an output that is an input of the same command is refused: the same path, a hard link, a file of an input folder, a folder holding an input") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_output_input");
  fs::create_directories(dir / "demo" / "frames");
  std::ofstream(dir / "demo" / "fingertips.csv") << "x";
  std::ofstream(dir / "calibration.json") << "{}";
  fs::create_hard_link(dir / "calibration.json", dir / "hard.json");
  using hudor::check_output_not_input;
  CHECK_THROWS_WITH(check_output_not_input(dir / "demo" / "fingertips.csv", "--out", dir / "demo", "--demo"),
                    Catch::Contains("--out '" + (dir / "demo" / "fingertips.csv").string() + "' is a file of --demo"));
  CHECK_THROWS_WITH(check_output_not_input(dir / "demo" / ".." / "calibration.json", "--out", dir / "calibration.json", "--calibration"),
                    Catch::Contains("is --calibration"));
  CHECK_THROWS_WITH(check_output_not_input(dir / "hard.json", "--out", dir / "calibration.json", "--calibration"), Catch::Contains("is --calibration"));
  CHECK_THROWS_WITH(check_output_not_input(dir, "--out", dir / "calibration.json", "--calibration", true), Catch::Contains("holds --calibration"));
  CHECK_NOTHROW(check_output_not_input(dir / "demo" / "trajectory.csv", "--out", dir / "demo", "--demo"));  // a new file beside the inputs
  CHECK_NOTHROW(check_output_not_input(dir / "other.csv", "--out", dir / "calibration.json", "--calibration"));
  fs::remove_all(dir);
}

TEST_CASE("a FIFO, a device or a missing file as an input is refused naming what it is, without blocking") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_input_kinds");
  REQUIRE(::mkfifo((dir / "pipe.urdf").c_str(), 0600) == 0);
  CHECK_THROWS_WITH(hudor::read_file(dir / "pipe.urdf"), Catch::Contains("pipe.urdf") && Catch::Contains("FIFO"));
  CHECK_THROWS_WITH(hudor::read_file("/dev/null"), Catch::Contains("/dev/null") && Catch::Contains("character device"));
  CHECK_THROWS_WITH(hudor::read_file(dir / "absent.json"), Catch::Contains("absent.json") && Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(hudor::write_file_atomically(dir / "pipe.urdf", "x"), Catch::Contains("FIFO"));
  fs::remove_all(dir);
}

TEST_CASE("a write beyond the file-size limit fails naming the file, leaving the old file and no temporary") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_file_size");
  hudor::write_file_atomically(dir / "checkpoint.bin", "the previous checkpoint");
  const pid_t child = ::fork();
  if (child == 0) {
    hudor::handle_stop_signals(false);  // what every app does first: SIGXFSZ ignored among others
    const rlimit limit{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    try {
      hudor::write_file_atomically(dir / "checkpoint.bin", std::string(100000, 'x'));
    } catch (const hudor::FileError& e) {
      const std::string what = e.what();
      ::_exit(what.find("checkpoint.bin") != std::string::npos && what.find("File too large") != std::string::npos ? 7 : 8);
    }
    ::_exit(9);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(WIFEXITED(status));  // not killed by SIGXFSZ
  CHECK(WEXITSTATUS(status) == 7);
  CHECK(text_of(dir / "checkpoint.bin") == "the previous checkpoint");
  CHECK(files_in(dir) == 1);
  fs::remove_all(dir);
}

TEST_CASE("a program is started without a shell: an argument holding $(...), backquotes, quotes and newlines is passed as it is") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_no_shell");
  const std::string name = "a $(touch INJECTED) `touch INJECTED2` 'q' \"d\"\nnext line";
  const hudor::ProgramEnding ending = hudor::run_program({"touch", name}, dir);
  CHECK(ending.ok());
  CHECK(fs::exists(dir / name));
  CHECK_FALSE(fs::exists(dir / "INJECTED"));
  CHECK_FALSE(fs::exists(dir / "INJECTED2"));
  CHECK(files_in(dir) == 1);
  CHECK_THROWS_WITH(hudor::run_program({"hudor-no-such-program"}), Catch::Contains("hudor-no-such-program") && Catch::Contains("installed"));
  fs::remove_all(dir);
}

TEST_CASE("a library's multi-line message becomes one line; control bytes quoted in a message are escaped") {
  CHECK(hudor::join_lines("Error: unknown target\nObject name = j1, line = 30\n") == "Error: unknown target; Object name = j1, line = 30");
  CHECK(std::string(hudor::FileError(hudor::join_lines("a\r\nb")).what()) == "a; b");
  CHECK(std::string(hudor::FileError("a\tb").what()) == "a\\x09b");
}

TEST_CASE("a PNG cut short or corrupted is named before a decoder sees it") {
  // A 1x1 grey PNG, its CRCs from Python's zlib.crc32 (an independent reference).
  const unsigned char png[] = {0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00,
                               0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00, 0x00, 0x3a, 0x7e, 0x9b, 0x55, 0x00, 0x00, 0x00, 0x0a, 0x49,
                               0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x68, 0x00, 0x00, 0x00, 0x82, 0x00, 0x81, 0xda, 0x45, 0x08, 0x3b, 0x00, 0x00,
                               0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  const std::string whole(reinterpret_cast<const char*>(png), sizeof png);
  CHECK(hudor::png_problem(whole).empty());
  CHECK_THAT(hudor::png_problem(whole.substr(0, 40)), Catch::Contains("truncated"));
  std::string flipped = whole;
  flipped[43] ^= 0x10;
  CHECK_THAT(hudor::png_problem(flipped), Catch::Contains("IDAT") && Catch::Contains("CRC"));
  CHECK_THAT(hudor::png_problem("GIF89a"), Catch::Contains("not a PNG"));
}

TEST_CASE("a content hash depends on the files' names and bytes, not on where the folder is") {
  const fs::path dir = hudor::test::process_scratch_dir("core_hash");
  for (const char* copy : {"a", "b"}) {
    fs::create_directories(dir / copy / "frames");
    std::ofstream(dir / copy / "x.json") << "{\"task\": 1}";
    std::ofstream(dir / copy / "frames" / "0.png") << "pixels";
  }
  const std::vector<fs::path> files{"x.json", "frames/0.png"};
  const std::string h = hudor::content_hash(dir / "a", files);
  CHECK(h.size() == 16);
  CHECK(hudor::content_hash(dir / "b", files) == h);
  std::ofstream(dir / "b" / "frames" / "0.png") << "pixelz";
  CHECK(hudor::content_hash(dir / "b", files) != h);
  CHECK_THROWS_WITH(hudor::content_hash(dir / "a", {"missing.csv"}), Catch::Contains("missing.csv"));
  fs::remove_all(dir);
}

TEST_CASE("a scratch folder is removed with its contents when its owner goes") {
  fs::path where;
  {
    const hudor::ScratchDirectory scratch("hudor-core-test");
    where = scratch.path();
    fs::create_directories(where / "scene");
    std::ofstream(where / "scene" / "model.xml") << "<mujoco/>";
    CHECK(fs::is_directory(where));
  }
  CHECK_FALSE(fs::exists(where));
}
