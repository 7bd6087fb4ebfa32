#pragma once
// The exploration standard-deviation schedule of DrQ-v2: a constant ("0.1") or a linear ramp
// ("linear(1.0, 0.1, 500000)": from 1.0 to 0.1 over 500k steps, then constant).

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "hudor/policy/error.hpp"

namespace hudor::policy {

/// std(step) = initial + min(step / duration_steps, 1) * (final - initial).
struct StdSchedule {
  double initial = 0.1;
  double final = 0.1;
  std::int64_t duration_steps = 0;  ///< 0: constant

  [[nodiscard]] double operator()(std::int64_t step) const {
    if (duration_steps <= 0) return initial;
    const double mix = std::clamp(static_cast<double>(step) / static_cast<double>(duration_steps), 0.0, 1.0);
    return initial + mix * (final - initial);
  }

  /// The schedule as text, in the form parse() reads.
  [[nodiscard]] std::string to_string() const {
    if (duration_steps <= 0) return std::to_string(initial);
    return "linear(" + std::to_string(initial) + "," + std::to_string(final) + "," + std::to_string(duration_steps) + ")";
  }

  /// Parses "0.1" or "linear(a, b, steps)"; throws PolicyError naming the string otherwise.
  static StdSchedule parse(std::string_view text) {
    const auto fail = [&](const std::string& why) -> PolicyError {
      return PolicyError("stddev_schedule '" + std::string(text) + "': " + why +
                         " (expected a number such as 0.1 or linear(initial, final, steps))");
    };
    const auto trim = [](std::string_view s) {
      while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
      while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
      return s;
    };
    const auto number = [&](std::string_view s, const char* what) {
      s = trim(s);
      double value = 0.0;
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
      if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(value))
        throw fail(std::string(what) + " '" + std::string(s) + "' is not a finite number");
      if (value < 0.0) throw fail(std::string(what) + " " + std::string(s) + " is negative");
      return value;
    };
    const std::string_view body = trim(text);
    StdSchedule out;
    if (body.starts_with("linear")) {
      std::string_view rest = trim(body.substr(6));
      if (!rest.starts_with('(') || !rest.ends_with(')')) throw fail("linear needs parentheses");
      rest = rest.substr(1, rest.size() - 2);
      const auto c1 = rest.find(',');
      const auto c2 = c1 == std::string_view::npos ? c1 : rest.find(',', c1 + 1);
      if (c2 == std::string_view::npos || rest.find(',', c2 + 1) != std::string_view::npos)
        throw fail("linear takes exactly three arguments");
      out.initial = number(rest.substr(0, c1), "initial");
      out.final = number(rest.substr(c1 + 1, c2 - c1 - 1), "final");
      const std::string_view steps_text = trim(rest.substr(c2 + 1));
      std::int64_t steps = 0;
      const auto [end, ec] = std::from_chars(steps_text.data(), steps_text.data() + steps_text.size(), steps);
      if (steps_text.empty() || ec != std::errc() || end != steps_text.data() + steps_text.size())
        throw fail("steps '" + std::string(steps_text) + "' is not an integer");
      if (steps <= 0) throw fail("steps " + std::string(steps_text) + " must be positive");
      out.duration_steps = steps;
      return out;
    }
    out.initial = out.final = number(body, "value");
    return out;
  }
};

}  // namespace hudor::policy
