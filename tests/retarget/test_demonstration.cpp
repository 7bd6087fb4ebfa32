// The on-disk demonstration format: round trips and every bad-input case with its message.

#include <catch2/catch.hpp>

#include "hudor/retarget/demonstration.hpp"
#include "retarget_test_data.hpp"

using namespace hudor;
using hudor::test::edit_file;
using hudor::test::require_error_with;

namespace {

void require_same(const retarget::Demonstration& a, const retarget::Demonstration& b) {
  CHECK(a.task == b.task);
  CHECK(a.fingertips.time_s == b.fingertips.time_s);
  CHECK(a.fingertips.position_m == b.fingertips.position_m);
  REQUIRE(a.fingertips.wrist_pose.size() == b.fingertips.wrist_pose.size());
  for (std::size_t k = 0; k < a.fingertips.wrist_pose.size(); ++k)
    CHECK(a.fingertips.wrist_pose[k].isApprox(b.fingertips.wrist_pose[k], 1e-14));
  CHECK(a.pinch.start_s == b.pinch.start_s);
  CHECK(a.pinch.end_s == b.pinch.end_s);
  CHECK(a.frames.source == b.frames.source);
  CHECK(a.frames.path == b.frames.path);
  CHECK(a.frames.time_s == b.frames.time_s);
  CHECK(a.intrinsics.fx_px == b.intrinsics.fx_px);
  CHECK(a.intrinsics.cy_px == b.intrinsics.cy_px);
  CHECK(a.intrinsics.width_px == b.intrinsics.width_px);
  CHECK(a.intrinsics.distortion == b.intrinsics.distortion);
  CHECK(a.calibration.H_OW.isApprox(b.calibration.H_OW, 1e-14));
  CHECK(a.calibration.H_RW.isApprox(b.calibration.H_RW, 1e-14));
  REQUIRE(a.calibration.H_CW.has_value() == b.calibration.H_CW.has_value());
  CHECK(a.table_marker_in_headset.time_s == b.table_marker_in_headset.time_s);
  REQUIRE(a.table_marker_in_headset.pose.size() == b.table_marker_in_headset.pose.size());
  for (std::size_t k = 0; k < a.table_marker_in_headset.pose.size(); ++k)
    CHECK(a.table_marker_in_headset.pose[k].isApprox(b.table_marker_in_headset.pose[k], 1e-14));
}

// A written, loadable demonstration folder for the bad-input cases to spoil.
std::filesystem::path good_folder(const std::string& name, bool with_wrist = true) {
  const auto dir = test::scratch_dir(name);
  test::write_with_placeholder_frames(dir, test::make_demonstration(120, with_wrist));
  REQUIRE_NOTHROW(retarget::load_demonstration(dir));
  return dir;
}

}  // namespace

TEST_CASE("a written demonstration loads back identical, numbers bit for bit", "[retarget][demonstration]") {
  const auto demo = test::make_demonstration();
  const auto dir = test::scratch_dir("round_trip_video");
  test::write_with_placeholder_frames(dir, demo);
  require_same(demo, retarget::load_demonstration(dir));
}

TEST_CASE("an image-sequence demonstration without wrist poses round trips", "[retarget][demonstration]") {
  auto demo = test::make_demonstration(90, false);
  demo.frames.source = retarget::FrameSource::images;
  demo.frames.path = "frames";
  demo.calibration.H_CW.reset();
  demo.table_marker_in_headset = {};
  const auto dir = test::scratch_dir("round_trip_images");
  test::write_with_placeholder_frames(dir, demo);
  const auto loaded = retarget::load_demonstration(dir);
  require_same(demo, loaded);
  CHECK_FALSE(loaded.fingertips.has_wrist());
}

TEST_CASE("a missing demonstration file is named", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("missing_file");
  std::filesystem::remove(dir / "fingertips.csv");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"fingertips.csv", "cannot open"});
  require_error_with([&] { (void)retarget::load_demonstration(dir / "nowhere"); }, {"nowhere", "not a demonstration folder"});
}

TEST_CASE("a missing video file is named with the manifest field", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("missing_video");
  std::filesystem::remove(dir / "video.mp4");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"video.mp4", "missing video file", "frames.file"});
}

TEST_CASE("a duplicate fingertip timestamp names the line, the column and the value", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("duplicate_time");
  auto demo = test::make_demonstration();
  // Line 4 holds sample 2: give it sample 1's timestamp.
  const std::string t1 = retarget::detail::format_number(demo.fingertips.time_s[1]);
  const std::string t2 = retarget::detail::format_number(demo.fingertips.time_s[2]);
  edit_file(dir / "fingertips.csv", "\n" + t2 + ",", "\n" + t1 + ",");
  require_error_with([&] { (void)retarget::load_demonstration(dir); },
                     {"fingertips.csv", "line 4", "column 'time_s'", "duplicate timestamp " + t1});
}

TEST_CASE("a fingertip timestamp going backwards names the line and the value", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("backwards_time");
  auto demo = test::make_demonstration();
  const std::string t5 = retarget::detail::format_number(demo.fingertips.time_s[5]);
  edit_file(dir / "fingertips.csv", "\n" + t5 + ",", "\n99.5,");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"fingertips.csv", "line 7", "timestamp 99.5", "earlier"});
}

TEST_CASE("a NaN fingertip coordinate names the line, the column and the value", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("nan_value", false);
  auto demo = test::make_demonstration(120, false);
  const std::string t3 = retarget::detail::format_number(demo.fingertips.time_s[3]);
  const std::string x = retarget::detail::format_number(demo.fingertips.position_m(0, 3));
  edit_file(dir / "fingertips.csv", "\n" + t3 + "," + x + ",", "\n" + t3 + ",nan,");
  require_error_with([&] { (void)retarget::load_demonstration(dir); },
                     {"fingertips.csv", "line 5", "column 'index_x'", "'nan'", "not finite"});
}

TEST_CASE("a non-numeric timestamp names the line and the value", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("text_value", false);
  auto demo = test::make_demonstration(120, false);
  const std::string t3 = retarget::detail::format_number(demo.fingertips.time_s[3]);
  edit_file(dir / "fingertips.csv", "\n" + t3 + ",", "\n12:00:01,");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"fingertips.csv", "line 5", "'12:00:01'", "not a number"});
}

TEST_CASE("a missing fingertip column is named", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("missing_column", false);
  edit_file(dir / "fingertips.csv", "thumb_y,", "thumb_w,");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"fingertips.csv", "missing column 'thumb_y'"});
}

TEST_CASE("a row with too few values names its line", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("short_row", false);
  std::string text = test::read_text(dir / "fingertips.csv");
  text += "200,1,2\n";
  test::write_text(dir / "fingertips.csv", text);
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"fingertips.csv", "line 122", "3 values", "13 columns"});
}

TEST_CASE("a partial wrist pose is a missing column", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("partial_wrist");
  edit_file(dir / "fingertips.csv", "wrist_qz", "wrist_q3");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"fingertips.csv", "missing column 'wrist_qz'"});
}

TEST_CASE("image frames without timestamps are a count mismatch", "[retarget][demonstration][bad_input]") {
  auto demo = test::make_demonstration(90, false);
  demo.frames.source = retarget::FrameSource::images;
  demo.frames.path = "frames";
  const auto dir = test::scratch_dir("extra_images");
  test::write_with_placeholder_frames(dir, demo);
  test::write_text(dir / "frames" / retarget::image_frame_name(demo.frames.size(), ".png"), "extra");
  require_error_with([&] { (void)retarget::load_demonstration(dir); },
                     {"frames", std::to_string(demo.frames.size() + 1) + " '.png' images", std::to_string(demo.frames.size()) + " timestamps",
                      "frames without timestamps"});
  std::filesystem::remove(dir / "frames" / retarget::image_frame_name(3, ".png"));
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"000003.png", "missing image for frame 3"});
}

TEST_CASE("frame timestamps out of order or misnumbered are named", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("frame_times");
  edit_file(dir / "frame_timestamps.csv", "\n2,", "\n7,");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"frame_timestamps.csv", "line 4", "column 'frame'", "'7'", "expected 2"});
  const auto dir2 = good_folder("frame_times_dup");
  const auto demo = test::make_demonstration();
  edit_file(dir2 / "frame_timestamps.csv", "\n2," + retarget::detail::format_number(demo.frames.time_s[2]),
            "\n2," + retarget::detail::format_number(demo.frames.time_s[1]));
  require_error_with([&] { (void)retarget::load_demonstration(dir2); }, {"frame_timestamps.csv", "line 4", "duplicate timestamp"});
}

TEST_CASE("a pinch outside the fingertip stream names the field and the value", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("pinch_outside");
  const auto demo = test::make_demonstration();
  edit_file(dir / "demonstration.json", retarget::detail::format_number(demo.pinch.end_s), "250.5");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"demonstration.json", "pinch.end_s", "250.5", "outside"});
  auto bad = demo;
  std::swap(bad.pinch.start_s, bad.pinch.end_s);
  require_error_with([&] { retarget::write_demonstration(test::scratch_dir("pinch_swapped"), bad); }, {"pinch.start_s", "before the end"});
}

TEST_CASE("manifest fields of the wrong type or value are named", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("manifest_fields");
  edit_file(dir / "demonstration.json", "\"source\": \"video\"", "\"source\": \"webcam\"");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"demonstration.json", "frames.source", "\"webcam\""});
  const auto dir2 = good_folder("manifest_units");
  edit_file(dir2 / "demonstration.json", "\"length_unit\": \"m\"", "\"length_unit\": \"mm\"");
  require_error_with([&] { (void)retarget::load_demonstration(dir2); }, {"demonstration.json", "length_unit", "\"mm\""});
  auto images = test::make_demonstration(90, false);
  images.frames.source = retarget::FrameSource::images;
  images.frames.path = "frames";
  const auto dir4 = test::scratch_dir("manifest_extension");
  test::write_with_placeholder_frames(dir4, images);
  edit_file(dir4 / "demonstration.json", "\"extension\": \".png\"", "\"extension\": \"png\"");
  require_error_with([&] { (void)retarget::load_demonstration(dir4); }, {"demonstration.json", "frames.extension", "\"png\""});
  const auto dir3 = good_folder("manifest_json");
  edit_file(dir3 / "demonstration.json", "{", "{{");
  require_error_with([&] { (void)retarget::load_demonstration(dir3); }, {"demonstration.json", "invalid JSON"});
}

TEST_CASE("bad camera intrinsics name the field and the value", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("intrinsics");
  edit_file(dir / "camera.json", "\"fx_px\": 600.5", "\"fx_px\": -600.5");
  require_error_with([&] { (void)retarget::load_demonstration(dir); }, {"camera.json", "fx_px", "-600.5", "not positive"});
  const auto dir2 = good_folder("intrinsics_distortion");
  edit_file(dir2 / "camera.json", "0.003", "0.003, 0.1");
  require_error_with([&] { (void)retarget::load_demonstration(dir2); }, {"camera.json", "distortion", "6 coefficients"});
}

TEST_CASE("the writer refuses what the loader would refuse", "[retarget][demonstration][bad_input]") {
  auto demo = test::make_demonstration();
  demo.fingertips.position_m(4, 10) = std::nan("");
  require_error_with([&] { retarget::write_demonstration(test::scratch_dir("write_nan"), demo); }, {"sample 10", "not finite"});
  demo = test::make_demonstration();
  demo.frames.time_s[3] = demo.frames.time_s[2];
  require_error_with([&] { retarget::write_demonstration(test::scratch_dir("write_frames"), demo); }, {"frame 3"});
}

TEST_CASE("fingertips go to the robot base by H_RW^-1 H_OW", "[retarget][demonstration]") {
  const auto demo = test::make_demonstration(20);
  const auto robot = retarget::fingertips_in_robot_frame(demo.fingertips, demo.calibration);
  const Eigen::Matrix4d H_OR = demo.calibration.H_RW.matrix().inverse() * demo.calibration.H_OW.matrix();
  for (int k = 0; k < 20; ++k)
    for (int f = 0; f < 4; ++f) {
      const Eigen::Vector4d a_o = demo.fingertips.fingertip(k, f).homogeneous();
      CHECK((robot.fingertip(k, f) - (H_OR * a_o).head<3>()).norm() < 1e-12);
    }
  CHECK(robot.wrist_pose[3].matrix().isApprox(H_OR * demo.fingertips.wrist_pose[3].matrix(), 1e-12));
}

TEST_CASE("a bad table marker pose names the file, the line and the quaternion", "[retarget][demonstration][bad_input]") {
  const auto dir = good_folder("table_marker_quaternion");
  const auto demo = test::make_demonstration();
  const std::string t = retarget::detail::format_number(demo.table_marker_in_headset.time_s[4]);
  std::string text = test::read_text(dir / "table_marker_headset.csv");
  const auto at = text.find("\n" + t + ",");
  REQUIRE(at != std::string::npos);
  text.replace(at, text.find('\n', at + 1) - at, "\n" + t + ",0,0,0.5,0.9,0,0,0");
  test::write_text(dir / "table_marker_headset.csv", text);
  require_error_with([&] { (void)retarget::load_demonstration(dir); },
                     {"table_marker_headset.csv", "line 6", "'qw'..'qz'", "not a unit quaternion", "0.9"});
}

TEST_CASE("H_OW from the recorded table marker averages samples 5 to 19", "[retarget][demonstration]") {
  auto demo = test::make_demonstration();
  // Samples outside 5..19 are far off: only the range may count.
  for (int k : {0, 1, 2, 3, 4, 20, 21}) demo.table_marker_in_headset.pose[k].translation() += Eigen::Vector3d(1, 1, 1);
  const std::span<const Eigen::Isometry3d> range(demo.table_marker_in_headset.pose.data() + 5, 15);
  const Eigen::Isometry3d expected = retarget::average_pose<double>(range).inverse();
  CHECK(retarget::headset_to_world_from_table_marker(demo.table_marker_in_headset).isApprox(expected, 1e-12));
  // The poses of the range rotate by 0.001 rad per sample about y: the mean is the middle one's rotation.
  const Eigen::Isometry3d middle = demo.table_marker_in_headset.pose[12];
  CHECK(Eigen::AngleAxisd(expected.rotation() * middle.rotation()).angle() < 1e-6);
  demo.table_marker_in_headset.pose.resize(10);
  demo.table_marker_in_headset.time_s.resize(10);
  require_error_with([&] { (void)retarget::headset_to_world_from_table_marker(demo.table_marker_in_headset); }, {"10 samples", "[5, 20)"});
}
