// hudor-codegen as a user runs it: --help, bad arguments, every kind of bad URDF (non-zero exit and
// one line naming the file, the element and the value), determinism and the golden headers.
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "hudor_test_support.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
  int code;
  std::string out;
  std::string err;
};

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path scratch(const std::string& name) {
  const fs::path dir = hudor::test::binary_dir() / "codegen_test_scratch" / name;
  fs::create_directories(dir);
  return dir;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

Run run(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = quote(HUDOR_CODEGEN_EXE) + " " + args + " >" + quote(out.string()) + " 2>" + quote(err.string());
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(out), read(err)};
}

// A URDF with a two-joint arm, `joint2` replaceable, tips "tip".
std::string arm_urdf(const std::string& joint2) {
  return R"(<robot name="arm">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  )" + joint2 + R"(
  <joint name="jt" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0.1 0 0"/></joint>
</robot>
)";
}

const std::string k_good_joint2 = R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)";

// Runs hudor-codegen on `urdf_text` and checks the failure: non-zero exit, exactly one line on
// stderr that contains every string of `expected`, and no header written.
void expect_rejected(const std::string& name, const std::string& urdf_text, const std::vector<std::string>& expected,
                     const std::string& extra_args = "--tips tip") {
  const fs::path dir = scratch(name);
  const fs::path urdf = dir / (name + ".urdf"), header = dir / "out.hpp";
  fs::remove(header);
  std::ofstream(urdf) << urdf_text;
  const Run r = run("--urdf " + quote(urdf.string()) + " " + extra_args + " --name Arm --out " + quote(header.string()), dir);
  INFO("stderr: " << r.err);
  CHECK(r.code != 0);
  REQUIRE(!r.err.empty());
  CHECK(r.err.back() == '\n');
  CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
  CHECK(r.err.find(name + ".urdf") != std::string::npos);
  for (const std::string& e : expected) CHECK(r.err.find(e) != std::string::npos);
  CHECK_FALSE(fs::exists(header));
}

}  // namespace

TEST_CASE("hudor-codegen --help prints the usage and exits 0") {
  const Run r = run("--help", scratch("help"));
  CHECK(r.code == 0);
  CHECK(r.out.find("--urdf FILE") != std::string::npos);
  CHECK(r.out.find("--tips") != std::string::npos);
}

TEST_CASE("hudor-codegen rejects unknown and incomplete arguments with one line") {
  const fs::path dir = scratch("args");
  for (const std::string& args : {std::string("--bogus"), std::string("--urdf"), std::string("--tips tip --name A --out x.hpp")}) {
    const Run r = run(args, dir);
    INFO(args << " -> " << r.err);
    CHECK(r.code != 0);
    CHECK(r.err.find('\n') == r.err.size() - 1);
  }
}

TEST_CASE("a missing URDF file is rejected naming the file") {
  const fs::path dir = scratch("missing");
  const Run r = run("--urdf " + quote((dir / "no_such_robot.urdf").string()) + " --tips tip --name A --out " +
                        quote((dir / "out.hpp").string()),
                    dir);
  CHECK(r.code != 0);
  CHECK(r.err.find("no_such_robot.urdf: does not exist") != std::string::npos);
  CHECK(r.err.find('\n') == r.err.size() - 1);
}

TEST_CASE("malformed XML is rejected with the line of the error") {
  expect_rejected("malformed", "<robot name=\"arm\">\n  <link name=\"base\">\n</robot>\n", {"malformed XML", ":2"});
}

TEST_CASE("an unknown tip link is rejected naming the tip") {
  expect_rejected("unknown_tip", arm_urdf(k_good_joint2), {"unknown tip link 'nope'"}, "--tips tip,nope");
}

TEST_CASE("a tip that is not below the root is rejected naming tip and root") {
  expect_rejected("tip_not_below_root", arm_urdf(k_good_joint2), {"tip link 'l1' is not below the root link 'l2'"},
                  "--root l2 --tips tip,l1");
}

TEST_CASE("several root links are rejected naming them") {
  expect_rejected("several_roots", arm_urdf(k_good_joint2 + "<link name=\"stray\"/>"),
                  {"several root links", "'base'", "'stray'"});
}

TEST_CASE("a cycle of joints is rejected naming the joint that closes it") {
  expect_rejected("cycle",
                  arm_urdf(k_good_joint2 + R"(<link name="a"/><link name="b"/>
    <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
    <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>)"),
                  {"closes a cycle", "<joint name=\"", "through link '"});
}

TEST_CASE("a link with two parent joints is rejected naming both joints") {
  expect_rejected("two_parents",
                  arm_urdf(k_good_joint2 + R"(<joint name="again" type="fixed"><parent link="base"/><child link="l2"/></joint>)"),
                  {"<joint name=\"again\">", "link 'l2' already has parent joint 'j2'"});
}

TEST_CASE("floating and planar joints are rejected as unsupported") {
  for (const std::string type : {"floating", "planar"}) {
    expect_rejected("unsupported_" + type,
                    arm_urdf("<joint name=\"j2\" type=\"" + type + "\"><parent link=\"l1\"/><child link=\"l2\"/></joint>"),
                    {"<joint name=\"j2\">", "joint type '" + type + "' is not supported"});
  }
}

TEST_CASE("an unknown joint type is rejected naming it") {
  expect_rejected("unknown_type", arm_urdf(R"(<joint name="j2" type="hinge"><parent link="l1"/><child link="l2"/></joint>)"),
                  {"<joint name=\"j2\">", "unknown joint type 'hinge'"});
}

TEST_CASE("a non-numeric attribute is rejected naming the element and the value") {
  expect_rejected("non_numeric", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 zero 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)"),
                  {"<joint name=\"j2\"> <origin>", "'xyz'", "\"0 zero 0.2\"", "not a number"});
}

TEST_CASE("a NaN attribute is rejected naming the element and the value") {
  expect_rejected("nan", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="nan" effort="1" velocity="1"/></joint>)"),
                  {"<joint name=\"j2\"> <limit>", "'upper'", "\"nan\"", "not a finite number"});
}

TEST_CASE("a wrong count of numbers is rejected naming the attribute") {
  expect_rejected("count", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)"),
                  {"<joint name=\"j2\"> <axis>", "'xyz'", "expected 3 numbers"});
}

TEST_CASE("a zero axis of a movable joint is rejected naming the joint") {
  expect_rejected("zero_axis", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)"),
                  {"<joint name=\"j2\">", "<axis xyz=\"0 0 0\"> is a zero axis"});
}

TEST_CASE("an inverted limit is rejected naming the joint and both values") {
  expect_rejected("inverted_limit", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1 0"/><limit lower="0.5" upper="-0.5" effort="1" velocity="1"/></joint>)"),
                  {"<joint name=\"j2\">", "inverted <limit lower=\"0.5\" upper=\"-0.5\">"});
}

TEST_CASE("a revolute joint without limit and a mimic of an unknown joint are rejected") {
  expect_rejected("no_limit", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1 0"/></joint>)"),
                  {"<joint name=\"j2\">", "needs a <limit>"});
  expect_rejected("mimic_unknown", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="ghost"/></joint>)"),
                  {"<joint name=\"j2\">", "<mimic joint=\"ghost\">", "no such joint"});
}

TEST_CASE("a joint naming a link that does not exist is rejected") {
  expect_rejected("missing_link", arm_urdf(R"(<joint name="j2" type="revolute"><parent link="l1"/><child link="l9"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)"),
                  {"<joint name=\"j2\">", "child link 'l9' does not exist"});
}

TEST_CASE("mesh collision geometry is rejected unless --no-collision is given") {
  const std::string urdf = arm_urdf(k_good_joint2 + R"(<link name="l3"><collision><geometry><mesh filename="x.stl"/></geometry></collision></link>
    <joint name="j3" type="fixed"><parent link="l2"/><child link="l3"/></joint>)");
  expect_rejected("mesh", urdf, {"<link name=\"l3\"> <collision> <mesh>", "--no-collision"});
  const fs::path dir = scratch("mesh_ok");
  std::ofstream(dir / "mesh_ok.urdf") << urdf;
  const Run r = run("--urdf " + quote((dir / "mesh_ok.urdf").string()) + " --tips tip --name Arm --no-collision --out " +
                        quote((dir / "out.hpp").string()),
                    dir);
  CHECK(r.code == 0);
  CHECK(read(dir / "out.hpp").find("std::array<hudor::CollisionShape, 0> collision_shapes") != std::string::npos);
}

TEST_CASE("generation is deterministic and does not depend on where the URDF lies") {
  const fs::path a = scratch("determinism_a"), b = scratch("determinism_b");
  std::ofstream(a / "arm.urdf") << arm_urdf(k_good_joint2);
  std::ofstream(b / "arm.urdf") << arm_urdf(k_good_joint2);
  for (const fs::path& d : {a, b, a}) {
    const Run r = run("--urdf " + quote((d / "arm.urdf").string()) + " --tips tip --name Arm --out " +
                          quote((d / ("out_" + std::to_string(d == a) + ".hpp")).string()),
                      d);
    REQUIRE(r.code == 0);
  }
  const std::string first = read(a / "out_1.hpp");
  CHECK(!first.empty());
  CHECK(first == read(b / "out_0.hpp"));
  CHECK(first.find(a.string()) == std::string::npos);  // no absolute paths
  CHECK(first.find("arm.urdf") != std::string::npos);
}

TEST_CASE("regenerating the checked-in robot headers from robots/*.urdf gives byte-identical files") {
  const fs::path dir = scratch("golden");
  std::istringstream specs(HUDOR_ROBOT_SPECS);
  std::string spec;
  int checked = 0, listed = 0;
  while (std::getline(specs, spec, '|')) {
    ++listed;
    const std::size_t c1 = spec.find(':'), c2 = spec.find(':', c1 + 1);
    const std::string robot = spec.substr(0, c1), cls = spec.substr(c1 + 1, c2 - c1 - 1), tips = spec.substr(c2 + 1);
    const fs::path urdf = hudor::test::source_dir() / "robots" / (robot + ".urdf");
    const fs::path golden = hudor::test::source_dir() / "include/hudor/robots" / (robot + ".hpp");
    if (!fs::exists(urdf) && !fs::exists(golden)) continue;
    const fs::path out = dir / (robot + ".hpp");
    const Run r = run("--urdf " + quote(urdf.string()) + " --tips " + tips + " --name " + cls +
                          " --namespace hudor::robots --out " + quote(out.string()),
                      dir);
    INFO(robot << ": " << r.err);
    REQUIRE(r.code == 0);
    INFO("include/hudor/robots/" << robot << ".hpp is stale: run the hudor-regenerate-robots target");
    CHECK(read(out) == read(golden));
    ++checked;
  }
  CHECK(checked == listed);  // every robot of codegen/robots.cmake
  CHECK(listed >= 4);
}

TEST_CASE("a bad command line exits 2, a bad URDF 1") {
  const fs::path dir = scratch("exit_codes");
  CHECK(run("--bogus", dir).code == 2);
  CHECK(run("--urdf " + quote((dir / "absent.urdf").string()) + " --tips tip --name Arm --out " + quote((dir / "out.hpp").string()), dir).code == 1);
}

TEST_CASE("a write that fails midway leaves the old header as it was") {
  // The process may write 16 KiB per file; the JACO + Allegro header is far larger. Issue 14: the old
  // header was truncated in place. Issue 26: SIGXFSZ killed it (exit 153) unless the shell ignored
  // the signal for it; hudor-codegen ignores it itself and reports the failed write.
  const fs::path dir = scratch("failed_write");
  const fs::path header = dir / "jaco_allegro.hpp";
  fs::remove(dir / "stderr.txt");
  std::ofstream(header) << "// the old header\n";
  const std::string args = "--urdf " + quote((hudor::test::source_dir() / "robots/jaco_allegro.urdf").string()) +
                           " --tips index_tip,middle_tip,ring_tip,thumb_tip --name JacoAllegro --force --out " + quote(header.string());
  const std::string cmd = "ulimit -f 16; " + quote(HUDOR_CODEGEN_EXE) + " " + args + " > /dev/null 2> " +
                          quote((dir / "stderr.txt").string());
  const int status = std::system(cmd.c_str());
  const std::string err = read(dir / "stderr.txt");
  INFO("stderr: " << err);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  CHECK(err.find("jaco_allegro.hpp") != std::string::npos);
  CHECK(err.find("File too large") != std::string::npos);
  CHECK(read(header) == "// the old header\n");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  CHECK(files == 2);  // the header and stderr.txt: no temporary left
}
