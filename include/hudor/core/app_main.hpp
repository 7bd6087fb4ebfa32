#pragma once
// The error boundary every app's main() runs its body in: any exception becomes one line on stderr,
// "<app>: <what was wrong>", naming the file where there is one, and an exit status (ExitStatus);
// never an abort. It also takes over SIGINT and SIGTERM (core/cleanup.hpp): a run with safe points
// stops at the next one, any other app removes its scratch and temporary files and exits.

#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <system_error>

#include "hudor/core/cleanup.hpp"
#include "hudor/core/error.hpp"
#include "hudor/core/arguments.hpp"

namespace hudor {

/// The apps' exit statuses (docs/reliability.md).
struct ExitStatus {
  static constexpr int ok = 0;
  static constexpr int error = 1;              ///< unusable input, a failed write, a refused output
  static constexpr int usage = 2;              ///< a bad command line
  static constexpr int nothing_converged = 3;  ///< the run finished but produced no usable result
  /// 128 + signal (130 for SIGINT, 143 for SIGTERM): the run was stopped by a signal.
  [[nodiscard]] static constexpr int stopped(int signal) { return 128 + signal; }
};

namespace internal {

[[nodiscard]] inline std::string describe(const std::filesystem::filesystem_error& e) {
  std::string where = e.path1().string();
  if (!e.path2().empty()) where += " -> " + e.path2().string();
  return (where.empty() ? std::string() : where + ": ") + e.code().message() + " (" + join_lines(e.what()) + ")";
}

}  // namespace internal

/// Whether the app stops at safe points on SIGINT/SIGTERM (a training or an evaluation) or exits at once.
enum class Signals { stop_at_safe_point, exit_now };

/// Runs body(argc, argv) inside the error boundary and returns its exit status: body's own, 0 after
/// --help (the usage on stdout), 2 for an ArgumentError (with the usage), 1 for anything thrown.
template <class Body>
int run_main(const std::string& app, const std::string& usage, int argc, char** argv, Body&& body,
             Signals signals = Signals::exit_now) {
  set_app_name(app);  // the name its temporaries and locks carry (core/files.hpp)
  handle_stop_signals(signals == Signals::stop_at_safe_point);
  const auto fail = [&](const std::string& message, int status) {
    std::cerr << app << ": " << join_lines(message) << "\n";
    return status;
  };
  try {
    return body(argc, argv);
  } catch (const HelpRequested&) {
    std::cout << usage << "\n";
    return ExitStatus::ok;
  } catch (const ArgumentError& e) {
    const bool short_usage = usage.find('\n') == std::string::npos;
    return fail(std::string(e.what()) + " (" + (short_usage ? usage : "see " + app + " --help") + ")", ExitStatus::usage);
  } catch (const hudor::Error& e) {
    return fail(e.what(), ExitStatus::error);
  } catch (const std::filesystem::filesystem_error& e) {
    return fail(internal::describe(e), ExitStatus::error);
  } catch (const std::bad_alloc&) {
    return fail("out of memory (is a size argument or an input file too large?)", ExitStatus::error);
  } catch (const std::exception& e) {
    return fail(e.what(), ExitStatus::error);
  } catch (...) {
    return fail("unknown error", ExitStatus::error);
  }
}

}  // namespace hudor
