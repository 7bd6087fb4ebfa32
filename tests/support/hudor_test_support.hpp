#pragma once
// Helpers shared by the Catch2 tests.

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace hudor::test {

inline std::filesystem::path source_dir() { return HUDOR_SOURCE_DIR; }
inline std::filesystem::path binary_dir() { return HUDOR_BINARY_DIR; }

// The reference material beside the checkout (../shared), or $HUDOR_SHARED_DIR.
inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("HUDOR_SHARED_DIR")) return env;
  return HUDOR_SHARED_DIR_DEFAULT;
}

// A scratch folder of this test process: ctest runs every TEST_CASE as its own process, in
// parallel, so a fixed name would let two of them overwrite each other's files.
inline std::filesystem::path process_scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// process_scratch_dir(name), emptied first.
inline std::filesystem::path fresh_scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A file's bytes ("" when it cannot be read).
inline std::string file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A training run's train_log.csv without its timing columns (physics_s .. episode_s: 8-15), one
// string a row: what two runs of the same seed must share.
inline std::vector<std::string> untimed_log_rows(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) {
    std::stringstream cells(line);
    std::string cell, row;
    for (int column = 0; std::getline(cells, cell, ','); ++column)
      if (column < 8 || column > 15) row += cell + ",";
    rows.push_back(row);
  }
  return rows;
}

}  // namespace hudor::test

// Ends the current TEST_CASE as skipped (ctest reports it so through SKIP_REGULAR_EXPRESSION).
#define HUDOR_SKIP(reason)                                  \
  do {                                                      \
    std::cout << "HUDOR_SKIPPED: " << (reason) << std::endl; \
    return;                                                 \
  } while (false)

// Skips the current TEST_CASE unless the given path below ../shared exists.
#define HUDOR_REQUIRE_SHARED(relative)                                                      \
  do {                                                                                      \
    if (!std::filesystem::exists(::hudor::test::shared_dir() / (relative)))                 \
      HUDOR_SKIP(std::string("../shared/") + (relative) + " is absent");                    \
  } while (false)
