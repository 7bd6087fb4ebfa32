#pragma once
// The one command-line parser of the apps: --flag value options and --switch flags, each declared
// once; --help (-h) anywhere asks for the usage. A bad argument throws ArgumentError with a
// one-line message naming the option and its value (run_main prints it with the usage and exits
// with status 2). Every size argument has an upper bound (SizeBounds), stated in the message.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "hudor/core/error.hpp"

namespace hudor {

/// A malformed, missing, unknown or out-of-bounds command-line argument (exit status 2).
class ArgumentError : public Error {
 public:
  using Error::Error;
};

/// Thrown by Arguments for --help or -h: run_main prints the usage on stdout and exits with 0.
struct HelpRequested {};

/// The upper bounds of the apps' size arguments: beyond them a run takes more memory or time than
/// any experiment of the paper's needs (the reference uses a 100 x 100 grid, 10 evaluation starts
/// and at most a few hundred episodes).
struct SizeBounds {
  static constexpr int grid = 500;         ///< query lattice per side (grid^2 points before the mask)
  static constexpr int points = 10000;     ///< farthest-point samples (the sampling is O(points x mask pixels))
  static constexpr int configs = 1000;     ///< evaluation starts per method
  static constexpr int episodes = 10000;   ///< training episodes (about 6 hours at 2 s an episode)
  static constexpr int envs = 64;          ///< parallel environments of a training run (a thread, a scene and a renderer each)
  static constexpr int frames = 100000;    ///< reward window (frames)
  static constexpr int image_px = 65536;   ///< image width or height (px)
  static constexpr double rate_hz = 1000;  ///< resampling rates (Hz)
  static constexpr double duration_s = 3600;  ///< recording and waiting times (s): an hour
  static constexpr double depth_bias_mm = 100;  ///< the headset's depth error (mm): 10 cm, far beyond any headset's
  static constexpr double area_scale = 3;  ///< the evaluation's area scale: 3 x 50 cm stays near the table
};

class Arguments {
 public:
  /// values: options that take a value; switches: options that do not; lists: options that take
  /// every following argument up to the next one starting with "--" (at least one).
  Arguments(int argc, char** argv, std::set<std::string> values, std::set<std::string> switches, std::set<std::string> lists = {}) {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--help" || arg == "-h") throw HelpRequested{};
    }
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (switches.count(arg)) {
        if (switches_.count(arg)) throw ArgumentError("option " + arg + " given twice");
        switches_.insert(arg);
      } else if (lists.count(arg)) {
        if (lists_.count(arg)) throw ArgumentError("option " + arg + " given twice");
        std::vector<std::string>& items = lists_[arg];
        while (i + 1 < argc && !std::string(argv[i + 1]).starts_with("--")) items.emplace_back(argv[++i]);
        if (items.empty()) throw ArgumentError("option " + arg + " needs at least one value");
      } else if (values.count(arg)) {
        if (i + 1 >= argc) throw ArgumentError("option " + arg + " needs a value");
        if (values_.count(arg)) throw ArgumentError("option " + arg + " given twice");
        values_[arg] = argv[++i];
      } else {
        throw ArgumentError("unknown option '" + arg + "'");
      }
    }
  }

  [[nodiscard]] bool has(const std::string& flag) const { return switches_.count(flag) || values_.count(flag) || lists_.count(flag); }
  /// The values of a list option; throws ArgumentError naming it when it is absent or a value is empty.
  [[nodiscard]] std::vector<std::string> required_list(const std::string& flag) const {
    const auto it = lists_.find(flag);
    if (it == lists_.end()) throw ArgumentError(flag + " is required");
    for (std::size_t k = 0; k < it->second.size(); ++k)
      if (it->second[k].empty()) throw ArgumentError(flag + ": value " + std::to_string(k + 1) + " is empty");
    return it->second;
  }
  [[nodiscard]] std::optional<std::string> get(const std::string& flag) const {
    const auto it = values_.find(flag);
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }
  [[nodiscard]] std::string required(const std::string& flag) const {
    const auto v = get(flag);
    if (!v) throw ArgumentError(flag + " is required");
    if (v->empty()) throw ArgumentError(flag + " is empty");
    return *v;
  }
  [[nodiscard]] std::string text(const std::string& flag, const std::string& fallback) const { return get(flag).value_or(fallback); }
  /// One of choices (fallback when absent).
  [[nodiscard]] std::string choice(const std::string& flag, const std::string& fallback, const std::vector<std::string>& choices) const {
    const std::string v = text(flag, fallback);
    for (const std::string& c : choices)
      if (v == c) return v;
    std::string all;
    for (const std::string& c : choices) all += (all.empty() ? "" : ", ") + c;
    throw ArgumentError(flag + " '" + v + "' is not one of " + all);
  }

  /// A non-negative integer (e.g. a seed).
  [[nodiscard]] std::uint64_t unsigned_integer(const std::string& flag, std::uint64_t fallback) const {
    const auto v = get(flag);
    if (!v) return fallback;
    try {
      std::size_t used = 0;
      if (v->empty() || v->front() == '-' || v->front() == '+' || v->front() == ' ') throw std::invalid_argument(*v);
      const auto value = std::stoull(*v, &used);
      if (used != v->size()) throw std::invalid_argument(*v);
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
  /// A finite number in [0, hi].
  [[nodiscard]] double non_negative_at_most(const std::string& flag, double fallback, double hi) const {
    const double value = non_negative(flag, fallback);
    if (value > hi) throw ArgumentError(flag + " '" + *get(flag) + "' is not a non-negative number at most " + number_text(hi));
    return value;
  }
  /// A finite number in (0, hi].
  [[nodiscard]] double positive_at_most(const std::string& flag, double fallback, double hi) const {
    const double value = positive(flag, fallback);
    if (value > hi) throw ArgumentError(flag + " '" + *get(flag) + "' is not a positive number at most " + number_text(hi));
    return value;
  }

 private:
  [[nodiscard]] static std::string number_text(double x) {
    std::string s = std::to_string(x);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }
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
  std::map<std::string, std::vector<std::string>> lists_;
};

}  // namespace hudor
