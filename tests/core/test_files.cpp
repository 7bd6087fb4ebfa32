// The core's output files: atomic replacement, append-only logs, staged folders, the removal of
// what killed processes left, content hashes, and scratch folders that do not outlive their owner.

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/files.hpp"
#include "hudor_test_support.hpp"

namespace fs = std::filesystem;

namespace {

std::string text_of(const fs::path& file) { return hudor::test::file_bytes(file); }

int files_in(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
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
    CHECK_FALSE(fs::exists(dir / "demo"));
    staged.commit();
  }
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

TEST_CASE("temporaries of processes no longer running are removed, a live process's are kept") {
  const fs::path dir = hudor::test::fresh_scratch_dir("core_stale");
  const std::string dead = std::to_string(dead_pid());
  std::ofstream(dir / ("checkpoint.tmp-" + dead + "-0.bin")) << "x";
  fs::create_directories(dir / ("demo.tmp-" + dead + "-3"));
  const fs::path mine = hudor::temporary_sibling(dir / "log.csv");
  std::ofstream(mine) << "x";
  std::ofstream(dir / "notes.tmp.txt") << "a user's file";
  CHECK(hudor::remove_stale_temporaries(dir) == 2);
  CHECK(fs::exists(mine));
  CHECK(fs::exists(dir / "notes.tmp.txt"));
  CHECK(files_in(dir) == 2);
  fs::remove_all(dir);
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
