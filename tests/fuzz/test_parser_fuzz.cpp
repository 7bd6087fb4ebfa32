// Parser fuzzing: every reader of a file a user hands to hudor gets many mutated versions of a valid
// file (truncations, byte flips and overwrites, inserted and deleted runs, numbers replaced by huge,
// negative or non-numbers, JSON values replaced by values of other types, binary sizes set to huge
// values with the checksum recomputed so that the field parser itself is reached, files replaced by
// folders or removed) and must either accept it or refuse it with a hudor::Error that names the
// file. Anything else (another exception, a crash, undefined behaviour under the sanitizer build,
// scripts/test.sh --sanitize) fails. The mutations are drawn from fixed seeds: a failure reproduces.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "generator.hpp"
#include "hudor/core/random.hpp"
#include "hudor/policy/checkpoint.hpp"
#include "hudor/policy/residual_policy.hpp"
#include "hudor/retarget/calibration.hpp"
#include "hudor/retarget/demonstration.hpp"
#include "hudor/sim/task_description.hpp"
#include "hudor/tracking/tracks_io.hpp"
#include "hudor_test_support.hpp"
#include "urdf_model.hpp"

namespace fs = std::filesystem;
namespace policy = hudor::policy;
namespace retarget = hudor::retarget;
namespace sim = hudor::sim;

namespace {

constexpr int k_inputs = 1200;  // per parser (issue 14 asks for at least 1,000)

std::string read_bytes(const fs::path& file) { return hudor::test::file_bytes(file); }

void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
}

fs::path fresh_dir(const std::string& name) { return hudor::test::fresh_scratch_dir("fuzz_" + name); }

/// Mutations of a byte string, reproducible from the seed (splitmix64).
class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::uint64_t next() { return rng_.next(); }
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }

  /// One mutation of bytes: what it did is in last().
  std::string mutate(std::string bytes) {
    static const std::vector<std::string> numbers{"99999999999999999999999", "1e308", "1e999", "-1e999", "-1", "0", "-0", "nan",
                                                  "inf", "4294967296", "2147483648", "-2147483649", "1.5", "0x10", "", "18446744073709551616"};
    switch (below(8)) {
      case 0:  // truncation
        last_ = "truncated";
        bytes.resize(below(bytes.size() + 1));
        break;
      case 1:  // bit flips
        last_ = "bit flips";
        for (std::size_t k = 0, n = 1 + below(8); k < n && !bytes.empty(); ++k) bytes[below(bytes.size())] ^= static_cast<char>(1u << below(8));
        break;
      case 2:  // random bytes over a run
        last_ = "overwritten bytes";
        if (!bytes.empty())
          for (std::size_t at = below(bytes.size()), n = 1 + below(16); n > 0 && at < bytes.size(); --n, ++at) bytes[at] = static_cast<char>(next());
        break;
      case 3: {  // inserted run (a copy of another part, or random bytes)
        last_ = "inserted run";
        const std::size_t at = below(bytes.size() + 1);
        std::string run;
        if (!bytes.empty() && below(2) == 0) run = bytes.substr(below(bytes.size()), 1 + below(64));
        else for (std::size_t n = 1 + below(16); n > 0; --n) run += static_cast<char>(next());
        bytes.insert(at, run);
        break;
      }
      case 4:  // deleted run
        last_ = "deleted run";
        if (!bytes.empty()) bytes.erase(below(bytes.size()), 1 + below(64));
        break;
      default: {  // a number replaced by an extreme one, several times
        last_ = "numbers replaced";
        for (std::size_t k = 0, n = 1 + below(3); k < n; ++k) {
          std::vector<std::size_t> starts;
          for (std::size_t i = 0; i < bytes.size(); ++i)
            if (std::isdigit(static_cast<unsigned char>(bytes[i])) && (i == 0 || !std::isdigit(static_cast<unsigned char>(bytes[i - 1]))))
              starts.push_back(i);
          if (starts.empty()) break;
          const std::size_t at = starts[below(starts.size())];
          std::size_t end = at;
          while (end < bytes.size() && (std::isdigit(static_cast<unsigned char>(bytes[end])) || bytes[end] == '.' || bytes[end] == 'e' ||
                                        bytes[end] == '-'))
            ++end;
          bytes.replace(at, end - at, numbers[below(numbers.size())]);
        }
      }
    }
    return bytes;
  }
  [[nodiscard]] const std::string& last() const { return last_; }

 private:
  hudor::SplitMix64 rng_;
  std::string last_;
};

/// A JSON document with one value replaced by a value of another kind (structure-aware mutation).
std::string mutate_json_value(const std::string& text, Mutator& m) {
  nlohmann::json j = nlohmann::json::parse(text);
  std::vector<nlohmann::json::json_pointer> leaves;
  std::function<void(const nlohmann::json&, const nlohmann::json::json_pointer&)> walk = [&](const nlohmann::json& v, const auto& at) {
    leaves.push_back(at);
    if (v.is_object())
      for (const auto& [key, child] : v.items()) walk(child, at / key);
    if (v.is_array())
      for (std::size_t i = 0; i < v.size(); ++i) walk(v[i], at / i);
  };
  walk(j, nlohmann::json::json_pointer());
  const auto& where = leaves[m.below(leaves.size())];
  const std::vector<nlohmann::json> values{nullptr, true, -1, 0, 4294967296LL, -9223372036854775807LL - 1, 18446744073709551615ULL, 1e308,
                                           -1e308, 0.5, "", "x", nlohmann::json::array(), nlohmann::json::object(),
                                           nlohmann::json::array({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13}), nlohmann::json::array({nullptr})};
  if (where.empty()) j = values[m.below(values.size())];
  else j[where] = values[m.below(values.size())];
  std::string out = j.dump();
  if (m.below(4) == 0) {  // a number beyond a double, as text: it parses to infinity
    const auto at = out.find("1e+308");
    if (at != std::string::npos) out.replace(at, 6, "1e999");
  }
  return out;
}

// One of eight file names that the inputs take in turn (name + ext: GCC 12 warns on "x" + std::string).
fs::path numbered(const fs::path& dir, const char* stem, int input, const char* extension) {
  std::string name = stem;
  name += std::to_string(input % 8);
  name += extension;
  return dir / name;
}

struct Tally {
  int accepted = 0, refused = 0;
};

/// Runs parse(); an exception must be a hudor::Error naming `names` (the file or folder).
template <class Parse>
void expect_clean(Tally& tally, const std::string& names, const std::string& mutation, int input, Parse&& parse) {
  try {
    parse();
    ++tally.accepted;
  } catch (const hudor::Error& e) {
    const std::string message = e.what();
    INFO("input " << input << " (" << mutation << "): " << message);
    CHECK(message.find(names) != std::string::npos);
    CHECK(message.find('\n') == std::string::npos);
    ++tally.refused;
  } catch (const std::exception& e) {
    FAIL("input " << input << " (" << mutation << "): not a hudor::Error: " << e.what());
  }
}

void report(const char* parser, const Tally& t) {
  std::cout << parser << ": " << t.accepted + t.refused << " mutated inputs, " << t.refused << " refused cleanly, " << t.accepted
            << " accepted\n";
  CHECK(t.accepted + t.refused >= 1000);
  CHECK(t.refused > t.accepted / 10);  // the mutations do reach the checks
}

retarget::Demonstration small_demonstration() {
  retarget::Demonstration demo;
  demo.task = "paper_sliding";
  auto& s = demo.fingertips;
  const int samples = 40;
  s.position_m.resize(12, samples);
  for (int k = 0; k < samples; ++k) {
    s.time_s.push_back(k / 60.0);
    for (int f = 0; f < 4; ++f) s.position_m.col(k).segment<3>(3 * f) = Eigen::Vector3d(0.1 * f + 0.001 * k, 0.02 * f, 0.3);
  }
  for (int k = 0; k < 6; ++k) {
    demo.table_marker_in_headset.time_s.push_back(k / 60.0);
    demo.table_marker_in_headset.pose.push_back(Eigen::Isometry3d(Eigen::Translation3d(0.05, -0.4, 0.7 + 0.001 * k)));
  }
  demo.pinch = {0.05, 0.5};
  for (int k = 0; k < 18; ++k) demo.frames.time_s.push_back(0.01 + k / 30.0);
  demo.frames.source = retarget::FrameSource::images;
  demo.frames.path = "frames";
  demo.intrinsics = {480, 480, 600.5, 601.25, 240.5, 239.75, {0.01, -0.02, 0.001, 0.0005, 0.003}};
  demo.calibration.H_OW = Eigen::Isometry3d(Eigen::Translation3d(0.5, -0.25, 1.0));
  demo.calibration.H_RW = Eigen::Isometry3d(Eigen::Translation3d(-0.3, 0.6, 0.1));
  demo.calibration.H_CW = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.4, 0.8));
  return demo;
}

/// k_inputs mutations of a JSON file's text (half of them a value replaced by another type's) in
/// dir, each parsed by parse(file).
template <class Parse>
void fuzz_json_file(Tally& tally, const fs::path& dir, const char* stem, const std::string& seed, Mutator& m, Parse&& parse) {
  for (int i = 0; i < k_inputs; ++i) {
    const fs::path file = numbered(dir, stem, i, ".json");
    const bool structural = m.below(2) == 0;
    write_bytes(file, structural ? mutate_json_value(seed, m) : m.mutate(seed));
    expect_clean(tally, file.string(), structural ? "JSON value" : m.last(), i, [&] { parse(file); });
  }
}

}  // namespace

TEST_CASE("the URDF reader and the generator refuse every mutated URDF cleanly") {
  const fs::path dir = fresh_dir("urdf");
  const std::string seed = read_bytes(hudor::test::source_dir() / "tests/codegen/test_robot.urdf");
  REQUIRE(!seed.empty());
  hudor::codegen::GenerateOptions options;
  options.class_name = "Fuzzed";
  options.tips = {"tip_a", "tip_b", "tip_c"};
  Mutator m(14001);
  Tally tally;
  for (int i = 0; i < k_inputs; ++i) {
    const fs::path file = numbered(dir, "robot_", i, ".urdf");
    write_bytes(file, m.mutate(seed));
    expect_clean(tally, file.string(), m.last(), i, [&] {
      const hudor::codegen::UrdfModel model = hudor::codegen::read_urdf(file.string());
      static_cast<void>(hudor::codegen::generate_header(model, options));
      hudor::codegen::check_with_urdfdom(model);
    });
  }
  // A folder where the URDF should be.
  fs::create_directories(dir / "folder.urdf");
  expect_clean(tally, "folder.urdf", "a folder", k_inputs, [&] { static_cast<void>(hudor::codegen::read_urdf((dir / "folder.urdf").string())); });
  report("URDF", tally);
  fs::remove_all(dir);
}

TEST_CASE("the .npy tracks reader refuses every mutated file cleanly") {
  const fs::path dir = fresh_dir("npy");
  hudor::tracking::PointTracksf tracks(6, 5);
  for (int t = 0; t < 6; ++t)
    for (int n = 0; n < 5; ++n) tracks.point(t, n) << 10.0f * n + t, 20.0f + t;
  tracks.visible.setConstant(true);
  tracks.visible(3, 2) = false;
  hudor::tracking::write_tracks(dir / "seed.npy", tracks);
  const std::string positions = read_bytes(dir / "seed.npy"), visibility = read_bytes(dir / "seed.vis.npy");
  const std::string cotracker = read_bytes(hudor::test::source_dir() / "tests/reward/fixtures/fish_X.npy");
  Mutator m(14002);
  Tally tally;
  for (int i = 0; i < k_inputs; ++i) {
    const fs::path file = numbered(dir, "t", i, ".npy");
    const bool mutate_visibility = m.below(3) == 0;
    write_bytes(file, mutate_visibility ? positions : m.mutate(m.below(2) ? positions : cotracker));
    write_bytes(hudor::tracking::visibility_path(file), mutate_visibility ? m.mutate(visibility) : visibility);
    // The header's shape, structurally: a dimension set to an extreme (an allocation must not follow it).
    if (m.below(6) == 0) {
      std::string bytes = read_bytes(file);
      const auto at = bytes.find("'shape': (");
      if (at != std::string::npos) bytes.replace(at + 10, 1, m.below(2) ? "999999999999" : "4294967297");
      write_bytes(file, bytes);
    }
    expect_clean(tally, dir.string(), m.last(), i, [&] {
      static_cast<void>(hudor::tracking::read_tracks<float>(file));
      static_cast<void>(hudor::tracking::read_tracks<double>(file, std::nullopt));
    });
  }
  fs::create_directories(dir / "folder.npy");
  expect_clean(tally, "folder.npy", "a folder", k_inputs, [&] { static_cast<void>(hudor::tracking::read_tracks<float>(dir / "folder.npy")); });
  report(".npy", tally);
  fs::remove_all(dir);
}

TEST_CASE("the demonstration folder reader refuses every mutated folder cleanly") {
  const fs::path dir = fresh_dir("demonstration");
  const retarget::Demonstration demo = small_demonstration();
  const fs::path seed_dir = dir / "seed";
  retarget::write_demonstration(seed_dir, demo);
  fs::create_directories(seed_dir / "frames");
  for (int k = 0; k < demo.frames.size(); ++k) write_bytes(seed_dir / "frames" / retarget::image_frame_name(k, ".png"), "png");
  REQUIRE_NOTHROW(retarget::load_demonstration(seed_dir));
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(seed_dir))
    if (e.is_regular_file()) files.push_back(e.path().filename());
  Mutator m(14003);
  Tally tally;
  const fs::path work = dir / "mutated";
  for (int i = 0; i < k_inputs; ++i) {
    fs::remove_all(work);
    fs::copy(seed_dir, work, fs::copy_options::recursive);
    const fs::path victim = work / files[m.below(files.size())];
    std::string mutation;
    switch (m.below(10)) {
      case 0:
        fs::remove(victim);
        mutation = "removed " + victim.filename().string();
        break;
      case 1:
        fs::remove(victim);
        fs::create_directories(victim);
        mutation = "folder for " + victim.filename().string();
        break;
      case 2:
        fs::remove(work / "frames" / retarget::image_frame_name(static_cast<int>(m.below(30)), ".png"));
        mutation = "a frame removed";
        break;
      case 3:
      case 4:
        if (victim.extension() == ".json") {
          write_bytes(victim, mutate_json_value(read_bytes(victim), m));
          mutation = "JSON value in " + victim.filename().string();
          break;
        }
        [[fallthrough]];
      default:
        write_bytes(victim, m.mutate(read_bytes(victim)));
        mutation = m.last() + " in " + victim.filename().string();
    }
    expect_clean(tally, work.string(), mutation, i, [&] { static_cast<void>(retarget::load_demonstration(work)); });
  }
  fs::remove_all(work);
  std::ofstream(work.string()) << "a file";
  expect_clean(tally, work.string(), "a file for the folder", k_inputs, [&] { static_cast<void>(retarget::load_demonstration(work)); });
  report("demonstration folder", tally);
  fs::remove_all(dir);
}

TEST_CASE("the calibration reader refuses every mutated calibration cleanly") {
  const fs::path dir = fresh_dir("calibration");
  retarget::save_calibration(dir / "seed.json", small_demonstration().calibration);
  const std::string seed = read_bytes(dir / "seed.json");
  Mutator m(14004);
  Tally tally;
  fuzz_json_file(tally, dir, "c", seed, m, [](const fs::path& file) { static_cast<void>(retarget::load_calibration(file)); });
  report("calibration", tally);
  fs::remove_all(dir);
}

TEST_CASE("the task file reader refuses every mutated task description cleanly") {
  const fs::path dir = fresh_dir("task");
  const std::string seed = read_bytes(hudor::test::source_dir() / "tasks/paper_sliding.json");
  REQUIRE(!seed.empty());
  Mutator m(14005);
  Tally tally;
  fuzz_json_file(tally, dir, "t", seed, m, [](const fs::path& file) { static_cast<void>(sim::load_task_description(file)); });
  fs::create_directories(dir / "folder.json");
  expect_clean(tally, "folder.json", "a folder", k_inputs, [&] { static_cast<void>(sim::load_task_description(dir / "folder.json")); });
  report("task file", tally);
  fs::remove_all(dir);
}

TEST_CASE("the checkpoint reader refuses every mutated checkpoint cleanly, with or without a valid checksum") {
  const fs::path dir = fresh_dir("checkpoint");
  policy::ResidualPolicyConfig<4> config;
  config.learner.hidden = {8};
  config.learner.replay_capacity = 64;
  config.learner.batch_size = 4;
  config.learner.num_seed_steps = 0;
  config.learner.num_expl_steps = 0;
  config.max_episode_steps = 6;
  policy::ResidualPolicy<float, 4> trained(config);
  policy::ResidualObservation<float, 4> obs;
  for (int episode = 0; episode < 3; ++episode) {
    trained.begin_episode();
    for (int t = 0; t < 5; ++t) {
      obs.targets.setConstant(0.01f * static_cast<float>(t + episode));
      static_cast<void>(trained.act(obs));
    }
    trained.end_episode(Eigen::VectorXd::LinSpaced(5, -1.0, -0.2), obs);
  }
  trained.save_checkpoint(dir / "seed.bin");
  const std::string seed = read_bytes(dir / "seed.bin");
  Mutator m(14006);
  Tally tally;
  for (int i = 0; i < k_inputs; ++i) {
    const fs::path file = numbered(dir, "c", i, ".bin");
    std::string bytes = seed;
    std::string mutation;
    const std::size_t header = policy::k_checkpoint_header_bytes;
    switch (m.below(4)) {
      case 0:  // anywhere, the checksum left as it was
        bytes = m.mutate(bytes);
        mutation = m.last();
        break;
      case 1: {  // a field's size or a matrix shape set to an extreme, checksum recomputed
        std::string payload = bytes.substr(header);
        const std::uint64_t extremes[] = {0xFFFFFFFFFFFFFFFFULL, 0x7FFFFFFFFFFFFFFFULL, 0x100000000ULL, 1ULL << 40, 0};
        const std::size_t at = m.below(payload.size() > 8 ? payload.size() - 8 : 1);
        std::memcpy(payload.data() + at, &extremes[m.below(5)], 8);
        bytes = bytes.substr(0, header) + payload;
        mutation = "extreme 8 bytes at payload offset " + std::to_string(at);
        [[fallthrough]];
      }
      case 2: {  // the payload mutated, then the size and checksum made to match
        std::string payload = bytes.substr(header);
        if (mutation.empty()) {
          payload = m.mutate(payload);
          mutation = m.last() + " in the payload";
        }
        const std::uint64_t size = payload.size(), sum = policy::fnv1a64(payload.data(), payload.size());
        bytes = bytes.substr(0, header);
        std::memcpy(bytes.data() + 12, &size, 8);
        std::memcpy(bytes.data() + 20, &sum, 8);
        bytes += payload;
        mutation += ", checksum recomputed";
        break;
      }
      default: {  // the header's announced size
        const std::uint64_t size = m.below(2) ? 0xFFFFFFFFFFFFFFFFULL : m.below(seed.size() * 2);
        std::memcpy(bytes.data() + 12, &size, 8);
        mutation = "payload size " + std::to_string(size);
      }
    }
    write_bytes(file, bytes);
    expect_clean(tally, file.string(), mutation, i, [&] {
      policy::ResidualPolicy<float, 4> loaded(config);
      loaded.load_checkpoint(file);
    });
  }
  fs::create_directories(dir / "folder.bin");
  expect_clean(tally, "folder.bin", "a folder", k_inputs, [&] {
    policy::ResidualPolicy<float, 4> loaded(config);
    loaded.load_checkpoint(dir / "folder.bin");
  });
  report("checkpoint", tally);
  fs::remove_all(dir);
}
