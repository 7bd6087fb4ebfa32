#pragma once
// File helpers shared by the demonstration and calibration formats: a strict CSV reader (header
// line, numbers only, line numbers in every message), lossless number formatting and JSON field
// access that names the file and the field path. Internal: the public API is in
// demonstration.hpp and calibration.hpp.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "hudor/core/files.hpp"
#include "hudor/retarget/error.hpp"

namespace hudor::retarget::detail {

[[noreturn]] inline void fail(const std::filesystem::path& file, const std::string& what) {
  throw RetargetError(file.string() + ": " + what);
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Shortest text that reads back to the same double (std::to_chars round-trips exactly).
inline std::string format_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// One data line of a CSV file, its cells trimmed, with its 1-based line number for messages.
struct CsvRow {
  int line = 0;
  std::vector<std::string> cells;
};

// A CSV file with a header line. Lines starting with '#' and blank lines are skipped.
struct CsvTable {
  std::filesystem::path file;
  std::vector<std::string> header;
  std::vector<CsvRow> rows;

  // The column named `name`, or -1.
  [[nodiscard]] int find_column(std::string_view name) const {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return static_cast<int>(c);
    return -1;
  }

  // The column named `name`; throws naming the file, the column and the header it read.
  [[nodiscard]] int require_column(std::string_view name) const {
    const int c = find_column(name);
    if (c < 0) {
      std::string joined;
      for (const auto& h : header) joined += (joined.empty() ? "" : ",") + h;
      fail(file, "missing column '" + std::string(name) + "' (header line: '" + joined + "')");
    }
    return c;
  }

  // The finite number in column `column` of `row`; throws with file, line, column and value.
  [[nodiscard]] double number(const CsvRow& row, int column) const {
    const std::string& text = row.cells[static_cast<std::size_t>(column)];
    double value = 0.0;
    const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
    const std::string where = "line " + std::to_string(row.line) + ", column '" + header[static_cast<std::size_t>(column)] + "'";
    if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size())
      fail(file, where + ": value '" + text + "' is not a number");
    if (!std::isfinite(value)) fail(file, where + ": value '" + text + "' is not finite (NaN or infinity)");
    return value;
  }
};

inline std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.emplace_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

inline CsvTable read_csv(const std::filesystem::path& file) {
  if (const std::string problem = input_file_problem(file); !problem.empty()) fail(file, "cannot open the file: it " + problem);
  std::ifstream in(file);
  if (!in) fail(file, "cannot open the file (missing or unreadable)");
  CsvTable table;
  table.file = file;
  std::string line;
  int line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    std::vector<std::string> cells = split_csv_line(content);
    if (!have_header) {
      table.header = std::move(cells);
      for (std::size_t c = 0; c < table.header.size(); ++c)
        for (std::size_t d = 0; d < c; ++d)
          if (table.header[c] == table.header[d])
            fail(file, "line " + std::to_string(line_number) + ": column '" + table.header[c] + "' appears twice in the header");
      have_header = true;
      continue;
    }
    if (cells.size() != table.header.size())
      fail(file, "line " + std::to_string(line_number) + ": " + std::to_string(cells.size()) + " values, but the header has " +
                     std::to_string(table.header.size()) + " columns");
    table.rows.push_back({line_number, std::move(cells)});
  }
  if (!have_header) fail(file, "empty file: no header line");
  return table;
}

inline void write_text_file(const std::filesystem::path& file, const std::string& text) {
  write_file_atomically<RetargetError>(file, text);  // a kill leaves the old file or the new one
}

inline nlohmann::json read_json(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) fail(file, "is a directory, not a file");
  if (const std::string problem = input_file_problem(file); !problem.empty()) fail(file, "cannot open the file: it " + problem);
  const std::string text = read_file<RetargetError>(file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(file, std::string("invalid JSON: ") + e.what());
  }
}

inline std::string json_value_text(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text;
}

// JSON field access that reports the file and the dotted path of the field.
struct JsonReader {
  std::filesystem::path file;

  [[nodiscard]] const nlohmann::json& field(const nlohmann::json& object, const std::string& path, std::string_view key) const {
    const std::string full = path.empty() ? std::string(key) : path + "." + std::string(key);
    if (!object.is_object()) fail(file, "field '" + path + "': expected an object, got " + json_value_text(object));
    const auto it = object.find(key);
    if (it == object.end()) fail(file, "missing field '" + full + "'");
    return *it;
  }

  [[nodiscard]] double number(const nlohmann::json& object, const std::string& path, std::string_view key) const {
    const nlohmann::json& value = field(object, path, key);
    const std::string full = path.empty() ? std::string(key) : path + "." + std::string(key);
    if (!value.is_number()) fail(file, "field '" + full + "': expected a number, got " + json_value_text(value));
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(file, "field '" + full + "': value " + json_value_text(value) + " is not finite");
    return x;
  }

  [[nodiscard]] int integer(const nlohmann::json& object, const std::string& path, std::string_view key) const {
    const nlohmann::json& value = field(object, path, key);
    const std::string full = path.empty() ? std::string(key) : path + "." + std::string(key);
    if (!value.is_number_integer()) fail(file, "field '" + full + "': expected an integer, got " + json_value_text(value));
    const bool fits = value.is_number_unsigned() ? value.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                                                 : value.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                                                       value.get<std::int64_t>() <= std::numeric_limits<int>::max();
    if (!fits) fail(file, "field '" + full + "': value " + json_value_text(value) + " is out of range");
    return value.get<int>();
  }

  [[nodiscard]] std::string string(const nlohmann::json& object, const std::string& path, std::string_view key) const {
    const nlohmann::json& value = field(object, path, key);
    const std::string full = path.empty() ? std::string(key) : path + "." + std::string(key);
    if (!value.is_string()) fail(file, "field '" + full + "': expected a string, got " + json_value_text(value));
    return value.get<std::string>();
  }

  // A string field that must equal `expected` (format tags, frame names, units).
  void expect_string(const nlohmann::json& object, const std::string& path, std::string_view key, std::string_view expected) const {
    const std::string value = string(object, path, key);
    const std::string full = path.empty() ? std::string(key) : path + "." + std::string(key);
    if (value != expected) fail(file, "field '" + full + "': expected \"" + std::string(expected) + "\", got \"" + value + "\"");
  }

  // An array of exactly `size` finite numbers (size < 0: any length).
  [[nodiscard]] std::vector<double> numbers(const nlohmann::json& object, const std::string& path, std::string_view key,
                                            int size) const {
    const nlohmann::json& value = field(object, path, key);
    const std::string full = path.empty() ? std::string(key) : path + "." + std::string(key);
    if (!value.is_array()) fail(file, "field '" + full + "': expected an array of numbers, got " + json_value_text(value));
    if (size >= 0 && value.size() != static_cast<std::size_t>(size))
      fail(file, "field '" + full + "': expected " + std::to_string(size) + " numbers, got " + json_value_text(value));
    std::vector<double> out;
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (!value[i].is_number() || !std::isfinite(value[i].get<double>()))
        fail(file, "field '" + full + "[" + std::to_string(i) + "]': expected a finite number, got " + json_value_text(value[i]));
      out.push_back(value[i].get<double>());
    }
    return out;
  }
};

}  // namespace hudor::retarget::detail
