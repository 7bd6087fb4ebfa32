#pragma once
// Command-line parsing shared by the example apps: --flag value options and --switch flags,
// each declared once; a bad argument throws ArgumentError with a one-line message that the app
// prints with its usage before exiting with status 2.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

namespace hudor::apps {

class ArgumentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Arguments {
 public:
  /// values: options that take a value; switches: options that do not.
  Arguments(int argc, char** argv, std::set<std::string> values, std::set<std::string> switches) {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (switches.count(arg)) {
        switches_.insert(arg);
      } else if (values.count(arg)) {
        if (i + 1 >= argc) throw ArgumentError("option " + arg + " needs a value");
        if (values_.count(arg)) throw ArgumentError("option " + arg + " given twice");
        values_[arg] = argv[++i];
      } else {
        throw ArgumentError("unknown option '" + arg + "'");
      }
    }
  }

  [[nodiscard]] bool has(const std::string& flag) const { return switches_.count(flag) || values_.count(flag); }
  [[nodiscard]] std::optional<std::string> get(const std::string& flag) const {
    const auto it = values_.find(flag);
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }
  [[nodiscard]] std::string required(const std::string& flag) const {
    const auto v = get(flag);
    if (!v) throw ArgumentError(flag + " is required");
    return *v;
  }
  [[nodiscard]] std::string text(const std::string& flag, const std::string& fallback) const { return get(flag).value_or(fallback); }

  /// A non-negative integer (e.g. a seed).
  [[nodiscard]] std::uint64_t unsigned_integer(const std::string& flag, std::uint64_t fallback) const {
    const auto v = get(flag);
    if (!v) return fallback;
    try {
      std::size_t used = 0;
      const auto value = std::stoull(*v, &used);
      if (used != v->size() || v->front() == '-') throw std::invalid_argument(*v);
      return value;
    } catch (const std::exception&) {
      throw ArgumentError(flag + " '" + *v + "' is not a non-negative integer");
    }
  }
  /// An integer in [lo, hi].
  [[nodiscard]] int integer(const std::string& flag, int fallback, int lo, int hi) const {
    const auto v = get(flag);
    if (!v) return fallback;
    try {
      std::size_t used = 0;
      const int value = std::stoi(*v, &used);
      if (used != v->size() || value < lo || value > hi) throw std::invalid_argument(*v);
      return value;
    } catch (const std::exception&) {
      throw ArgumentError(flag + " '" + *v + "' is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
  }
  /// A finite number > 0.
  [[nodiscard]] double positive(const std::string& flag, double fallback) const {
    return number(flag, fallback, false, "a positive number");
  }
  /// A finite number >= 0.
  [[nodiscard]] double non_negative(const std::string& flag, double fallback) const {
    return number(flag, fallback, true, "a non-negative number");
  }

 private:
  [[nodiscard]] double number(const std::string& flag, double fallback, bool zero_allowed, const std::string& what) const {
    const auto v = get(flag);
    if (!v) return fallback;
    char* end = nullptr;
    const double value = std::strtod(v->c_str(), &end);
    if (v->empty() || end != v->c_str() + v->size() || !std::isfinite(value) || !(value > 0 || (zero_allowed && value == 0)))
      throw ArgumentError(flag + " '" + *v + "' is not " + what);
    return value;
  }

  std::map<std::string, std::string> values_;
  std::set<std::string> switches_;
};

}  // namespace hudor::apps
