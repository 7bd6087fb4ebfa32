// The apps' one command-line parser (core/arguments.hpp): bounds named in the message, --help,
// repeated and unknown options, list options.

#include <set>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "hudor/core/arguments.hpp"

namespace {

hudor::Arguments parse(std::vector<std::string> words, std::set<std::string> values, std::set<std::string> switches = {},
                       std::set<std::string> lists = {}) {
  std::vector<char*> argv{const_cast<char*>("app")};
  for (std::string& w : words) argv.push_back(w.data());
  return hudor::Arguments(static_cast<int>(argv.size()), argv.data(), std::move(values), std::move(switches), std::move(lists));
}

}  // namespace

TEST_CASE("a size argument beyond its bound is refused with the bound in the message") {
  const hudor::Arguments args = parse({"--configs", "100000", "--grid", "30000", "--rate", "1e9"}, {"--configs", "--grid", "--rate"});
  CHECK_THROWS_WITH(args.integer("--configs", 10, 1, hudor::SizeBounds::configs), Catch::Contains("--configs") && Catch::Contains("1000]"));
  CHECK_THROWS_WITH(args.integer("--grid", 50, 2, hudor::SizeBounds::grid), Catch::Contains("--grid '30000'") && Catch::Contains("500]"));
  CHECK_THROWS_WITH(args.positive_at_most("--rate", 5, hudor::SizeBounds::rate_hz), Catch::Contains("at most 1000"));
}

TEST_CASE("--help anywhere asks for the usage, a repeated or unknown option is refused") {
  CHECK_THROWS_AS(parse({"--grid", "3", "--help"}, {"--grid"}), hudor::HelpRequested);
  CHECK_THROWS_WITH(parse({"--json", "--json"}, {}, {"--json"}), Catch::Contains("given twice"));
  CHECK_THROWS_WITH(parse({"--bogus"}, {}), Catch::Contains("'--bogus'"));
  CHECK_THROWS_WITH(parse({"--align", "dtw"}, {"--align"}).choice("--align", "truncate", {"truncate", "resample"}),
                    Catch::Contains("'dtw'") && Catch::Contains("truncate, resample"));
}

TEST_CASE("a list option takes every argument up to the next option, at least one") {
  const hudor::Arguments args = parse({"--demos", "a", "b c", "--out", "o", "--quiet"}, {"--out"}, {"--quiet"}, {"--demos"});
  CHECK(args.required_list("--demos") == std::vector<std::string>{"a", "b c"});
  CHECK(args.required("--out") == "o");
  CHECK(args.has("--quiet"));
  CHECK(args.has("--demos"));
  CHECK_THROWS_WITH(parse({"--demos", "--out", "o"}, {"--out"}, {}, {"--demos"}), Catch::Contains("--demos needs at least one value"));
  CHECK_THROWS_WITH(parse({"--demos", "a", "--demos", "b"}, {}, {}, {"--demos"}), Catch::Contains("given twice"));
  CHECK_THROWS_WITH(parse({"--out", "o"}, {"--out"}, {}, {"--demos"}).required_list("--demos"), Catch::Contains("--demos is required"));
  CHECK_THROWS_WITH(parse({"--demos", "a", ""}, {}, {}, {"--demos"}).required_list("--demos"), Catch::Contains("value 2 is empty"));
}
