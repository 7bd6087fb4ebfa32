// .npy point tracks: files written by NumPy (fixtures/make_fixtures.py) and round trips.

#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hudor/tracking/tracks_io.hpp"
#include "reward_fixtures.hpp"

namespace fs = std::filesystem;
using hudor::tracking::PointTracksd;
using hudor::tracking::PointTracksf;
using hudor::tracking::read_tracks;
using hudor::tracking::TrackingError;
using hudor::tracking::visibility_path;

namespace {

fs::path fixture(const std::string& name) { return hudor::test::reward_fixture(name); }

// The positions and visibility make_fixtures.py writes.
double known_x(int t, int n) { return 10.0 * t + n + 0.25; }
double known_y(int t, int n) { return 100.0 + 5.0 * t - n + 0.5; }
bool known_visible(int t, int n) { return (t + 2 * n) % 5 != 0; }

template <class Scalar>
void check_known(const hudor::tracking::PointTracks<Scalar>& tracks, bool with_visibility) {
  REQUIRE(tracks.num_frames() == 4);
  REQUIRE(tracks.num_points() == 3);
  for (int t = 0; t < 4; ++t) {
    for (int n = 0; n < 3; ++n) {
      CHECK(tracks.point(t, n).x() == Approx(known_x(t, n)));
      CHECK(tracks.point(t, n).y() == Approx(known_y(t, n)));
      CHECK(tracks.visible(t, n) == (with_visibility ? known_visible(t, n) : true));
    }
  }
}

// The message of the TrackingError that reading `name` throws.
std::string read_error(const std::string& name) {
  try {
    (void)read_tracks<float>(fixture(name));
  } catch (const TrackingError& e) {
    return e.what();
  }
  return "no error";
}

fs::path temp_file(const std::string& name) {
  // One directory per process: ctest runs test cases (and other build trees) in parallel.
  const auto dir = fs::temp_directory_path() / ("hudor_test_tracks_io_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir / name;
}

}  // namespace

TEST_CASE("the visibility file of X.npy is X.vis.npy") {
  CHECK(visibility_path("a/b/tracks.npy") == fs::path("a/b/tracks.vis.npy"));
  CHECK(visibility_path("tracks") == fs::path("tracks.vis.npy"));
}

TEST_CASE("float32 (T, N, 2) tracks with bool visibility written by NumPy are read exactly") {
  check_known(read_tracks<float>(fixture("tracks_f32.npy")), true);
  check_known(read_tracks<double>(fixture("tracks_f32.npy")), true);
}

TEST_CASE("CoTracker's float64 (1, T, N, 2) tracks with uint8 (1, T, N) visibility are read") {
  check_known(read_tracks<double>(fixture("tracks_cotracker.npy")), true);
}

TEST_CASE("tracks without a visibility file are all visible") {
  check_known(read_tracks<float>(fixture("tracks_f32.npy"), std::nullopt), false);
}

TEST_CASE("npy format versions 2.0 and 3.0 are read") {
  check_known(read_tracks<float>(fixture("tracks_v2.npy")), false);
  check_known(read_tracks<float>(fixture("tracks_v3.npy")), false);
}

TEST_CASE("big-endian float64 tracks are byte-swapped on reading") {
  check_known(read_tracks<double>(fixture("tracks_big_endian.npy")), false);
}

TEST_CASE("written tracks read back identically, in float32 and float64") {
  PointTracksd tracks(5, 7);
  for (int t = 0; t < 5; ++t)
    for (int n = 0; n < 7; ++n) {
      tracks.point(t, n) << 0.1 * t + 3.0 * n, 480.0 - t * n / 3.0;
      tracks.visible(t, n) = (t * 7 + n) % 3 != 0;
    }
  const auto file = temp_file("round_trip.npy");
  hudor::tracking::write_tracks(file, tracks, hudor::tracking::npy::DType::float64);
  const auto back = read_tracks<double>(file);
  CHECK(back.positions == tracks.positions);
  CHECK((back.visible == tracks.visible).all());

  hudor::tracking::write_tracks(file, tracks, hudor::tracking::npy::DType::float32);
  const auto back32 = read_tracks<float>(file);
  CHECK(back32.positions == tracks.positions.cast<float>());
  CHECK((back32.visible == tracks.visible).all());
}

TEST_CASE("a written .npy has a NumPy header padded to 64 bytes") {
  PointTracksf tracks(2, 3);
  const auto file = temp_file("header.npy");
  hudor::tracking::write_tracks(file, tracks);
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t data_bytes = 2 * 3 * 2 * 4;
  REQUIRE(bytes.size() > data_bytes);
  const std::size_t data_start = bytes.size() - data_bytes;
  CHECK(data_start % 64 == 0);
  CHECK(bytes.substr(1, 5) == "NUMPY");
  CHECK(bytes[data_start - 1] == '\n');
  CHECK(bytes.find("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3, 2), }") == 10);
}

TEST_CASE("a wrong dtype is refused, naming the file, the field and the dtype") {
  const auto message = read_error("bad_dtype_int64.npy");
  CHECK_THAT(message, Catch::Contains("bad_dtype_int64.npy") && Catch::Contains("'descr'") && Catch::Contains("<i8"));
}

TEST_CASE("a NaN position is refused, naming the frame, the point and the axis") {
  CHECK_THAT(read_error("bad_nan.npy"), Catch::Contains("'positions'") && Catch::Contains("frame 2, point 1, y") &&
                                            Catch::Contains("nan"));
}

TEST_CASE("a truncated file is refused") {
  CHECK_THAT(read_error("bad_truncated.npy"), Catch::Contains("bad_truncated.npy") && Catch::Contains("truncated") &&
                                                  Catch::Contains("needs 96 bytes, file has 91"));
}

TEST_CASE("a file that is not .npy or of an unknown version is refused") {
  CHECK_THAT(read_error("bad_magic.npy"), Catch::Contains("'magic'"));
  CHECK_THAT(read_error("bad_version.npy"), Catch::Contains("'version'") && Catch::Contains("4.0"));
  CHECK_THAT(read_error("does_not_exist.npy"), Catch::Contains("cannot open"));
}

TEST_CASE("Fortran-ordered arrays are refused") {
  CHECK_THAT(read_error("bad_fortran.npy"), Catch::Contains("'fortran_order'"));
}

TEST_CASE("shapes other than (T, N, 2) or (1, T, N, 2) are refused") {
  CHECK_THAT(read_error("bad_three_coordinates.npy"), Catch::Contains("'shape'") && Catch::Contains("(4, 3, 3)"));
  CHECK_THAT(read_error("bad_batch2.npy"), Catch::Contains("batch size 2"));
}

TEST_CASE("empty tracks (T = 0 or N = 0) are refused") {
  CHECK_THAT(read_error("bad_empty_points.npy"), Catch::Contains("'shape'") && Catch::Contains("(4, 0, 2)"));
  CHECK_THAT(read_error("bad_empty_frames.npy"), Catch::Contains("'shape'") && Catch::Contains("(0, 3, 2)"));
  CHECK_THROWS_AS(hudor::tracking::write_tracks(temp_file("empty.npy"), PointTracksf(3, 0)), TrackingError);
}

TEST_CASE("a visibility file of the wrong shape, dtype or value is refused") {
  CHECK_THAT(read_error("bad_visibility_shape.npy"),
             Catch::Contains("bad_visibility_shape.vis.npy") && Catch::Contains("(4, 4)") && Catch::Contains("(4, 3)"));
  CHECK_THAT(read_error("bad_visibility_float.npy"), Catch::Contains("'descr'") && Catch::Contains("float32"));
  CHECK_THAT(read_error("bad_visibility_value.npy"),
             Catch::Contains("'visibility'") && Catch::Contains("frame 1, point 2 is 2"));
}

TEST_CASE("tracks with a NaN are refused by validate_tracks and write_tracks") {
  PointTracksf tracks(2, 2);
  tracks.point(1, 0).x() = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(hudor::tracking::validate_tracks(tracks, "robot"), Catch::Contains("robot") &&
                                                                           Catch::Contains("frame 1, point 0, x"));
  CHECK_THROWS_AS(hudor::tracking::write_tracks(temp_file("nan.npy"), tracks), TrackingError);
}
