#pragma once
// Alignment of a demonstration's two streams: the fingertip samples (about 60 Hz, the headset)
// and the camera frames (their own rate). The aligned demonstration has one step per camera frame
// chosen at `rate_hz` between the pinch start and end, with the fingertips sampled at that
// frame's timestamp.
//
// The rules follow the reference code: the pinch start and end are each snapped to the nearest
// fingertip sample (object-rewards utils/data.py), and the steps take, for the reference times
// start + k / rate_hz, the first camera frame whose timestamp is >= the reference time (the
// group's preprocessor). Gaps in either stream longer than a bound are errors, never
// interpolated over.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/retarget/demonstration.hpp"
#include "hudor/retarget/error.hpp"
#include "hudor/retarget/io_detail.hpp"

namespace hudor::retarget {

/// Timestamps closer than this are the same instant when steps pick frames (1 ns).
inline constexpr double k_time_tolerance_s = 1e-9;

/// How the fingertips are sampled at a camera frame's timestamp.
enum class Interpolation {
  nearest,  ///< the nearest fingertip sample (the earlier one on a tie)
  linear,   ///< linear between the two samples around it (wrist rotations by slerp)
};

struct AlignmentOptions {
  double rate_hz = 5.0;  ///< steps per second (the reference code's SAMPLE_WRITER_FPS / DEPLOY_FREQ)
  Interpolation interpolation = Interpolation::linear;
  double max_fingertip_gap_s = 0.1;  ///< longest allowed time between fingertip samples (60 Hz: 6 periods)
  double max_frame_gap_s = 0.5;      ///< longest allowed time between camera frames, and from a reference time to its frame
};

/// The demonstration on its steps, ready for retargeting.
struct AlignedDemonstration {
  std::vector<double> time_s;   ///< step times: the chosen camera frames' timestamps
  std::vector<int> frame_index; ///< the camera frame of each step
  /// Column k: the fingertips at step k, rows 3f..3f+2 fingertip f, in the input stream's frame (m).
  Eigen::Matrix<double, 3 * k_num_fingertips, Eigen::Dynamic> fingertip_m;
  std::vector<Eigen::Isometry3d> wrist_pose;  ///< one per step when the stream has wrist poses
  double start_s = 0.0;  ///< the pinch start, snapped to the nearest fingertip sample
  double end_s = 0.0;    ///< the pinch end, snapped likewise

  [[nodiscard]] int size() const { return static_cast<int>(time_s.size()); }
};

namespace detail {

// The index of the sample nearest to t (the earlier one on a tie); `t` must be non-empty.
inline std::size_t nearest_index(const std::vector<double>& t, double query) {
  const auto it = std::lower_bound(t.begin(), t.end(), query);
  if (it == t.begin()) return 0;
  if (it == t.end()) return t.size() - 1;
  const auto after = static_cast<std::size_t>(it - t.begin());
  return (t[after] - query < query - t[after - 1]) ? after : after - 1;
}

inline std::string seconds(double t) { return format_number(t) + " s"; }

}  // namespace detail

/// Samples the fingertip stream at time `t_s` (inside the stream's range) into `fingertip_m`
/// (12 x 1) and, when the stream has them, `wrist_pose`. No allocation; the caller has checked
/// for gaps.
template <class Derived>
void sample_fingertips(const FingertipStream& stream, double t_s, Interpolation interpolation,
                       const Eigen::MatrixBase<Derived>& fingertip_m_, Eigen::Isometry3d* wrist_pose = nullptr) {
  auto& fingertip_m = const_cast<Eigen::MatrixBase<Derived>&>(fingertip_m_);
  const auto& t = stream.time_s;
  eigen_assert(!t.empty() && t_s >= t.front() && t_s <= t.back());
  const auto upper = std::upper_bound(t.begin(), t.end(), t_s);
  const std::size_t i1 = std::min(static_cast<std::size_t>(upper - t.begin()), t.size() - 1);
  const std::size_t i0 = i1 == 0 ? 0 : i1 - 1;
  double alpha = (i1 == i0) ? 0.0 : (t_s - t[i0]) / (t[i1] - t[i0]);
  alpha = std::clamp(alpha, 0.0, 1.0);  // only at the stream's ends, where t_s equals an end sample
  if (interpolation == Interpolation::nearest) alpha = (alpha > 0.5) ? 1.0 : 0.0;
  const auto c0 = static_cast<Eigen::Index>(i0);
  const auto c1 = static_cast<Eigen::Index>(i1);
  fingertip_m = (1.0 - alpha) * stream.position_m.col(c0) + alpha * stream.position_m.col(c1);
  if (wrist_pose != nullptr && stream.has_wrist()) {
    const Eigen::Isometry3d& H0 = stream.wrist_pose[i0];
    const Eigen::Isometry3d& H1 = stream.wrist_pose[i1];
    wrist_pose->setIdentity();
    wrist_pose->linear() = Eigen::Quaterniond(H0.rotation()).slerp(alpha, Eigen::Quaterniond(H1.rotation())).toRotationMatrix();
    wrist_pose->translation() = (1.0 - alpha) * H0.translation() + alpha * H1.translation();
  }
}

/// Aligns the fingertip stream with the camera frames (see the file comment). Throws
/// RetargetError naming the time and the gap when either stream has a gap longer than its bound
/// between the pinch start and end, when the rate asks for more steps than there are frames, or
/// when an option is out of range.
[[nodiscard]] inline AlignedDemonstration align_demonstration(const FingertipStream& fingertips,
                                                              const std::vector<double>& frame_time_s,
                                                              const PinchEvents& pinch, const AlignmentOptions& options = {}) {
  using detail::seconds;
  const auto fail = [](const std::string& what) { throw RetargetError("alignment: " + what); };
  if (!(options.rate_hz > 0.0) || !std::isfinite(options.rate_hz)) fail("option rate_hz = " + detail::format_number(options.rate_hz) + " must be positive");
  if (!(options.max_fingertip_gap_s > 0.0))
    fail("option max_fingertip_gap_s = " + detail::format_number(options.max_fingertip_gap_s) + " must be positive");
  if (!(options.max_frame_gap_s > 0.0)) fail("option max_frame_gap_s = " + detail::format_number(options.max_frame_gap_s) + " must be positive");
  if (fingertips.size() == 0) fail("no fingertip samples");
  if (frame_time_s.empty()) fail("no camera frames");
  if (!(pinch.start_s < pinch.end_s))
    fail("pinch start " + seconds(pinch.start_s) + " is not before the pinch end " + seconds(pinch.end_s));

  const auto& t = fingertips.time_s;
  AlignedDemonstration out;
  const std::size_t first_sample = detail::nearest_index(t, pinch.start_s);
  const std::size_t last_sample = detail::nearest_index(t, pinch.end_s);
  out.start_s = t[first_sample];
  out.end_s = t[last_sample];
  for (std::size_t k = first_sample + 1; k <= last_sample; ++k)
    if (t[k] - t[k - 1] > options.max_fingertip_gap_s)
      fail("fingertip gap of " + seconds(t[k] - t[k - 1]) + " at " + seconds(t[k - 1]) + " (to the next sample at " + seconds(t[k]) +
           "), longer than max_fingertip_gap_s = " + seconds(options.max_fingertip_gap_s));

  const auto frames_begin = std::lower_bound(frame_time_s.begin(), frame_time_s.end(), out.start_s);
  for (auto it = frames_begin; it != frame_time_s.end() && *it <= out.end_s; ++it) {
    const double previous = (it == frames_begin) ? out.start_s : *(it - 1);
    if (*it - previous > options.max_frame_gap_s)
      fail("camera frame gap of " + seconds(*it - previous) + " at " + seconds(previous) + " (frame " +
           std::to_string(it - frame_time_s.begin()) + " at " + seconds(*it) + "), longer than max_frame_gap_s = " +
           seconds(options.max_frame_gap_s));
  }

  const double period_s = 1.0 / options.rate_hz;
  for (long k = 0;; ++k) {
    const double reference_s = out.start_s + static_cast<double>(k) * period_s;
    if (reference_s > out.end_s + k_time_tolerance_s) break;
    // A frame within k_time_tolerance_s before the reference counts as at it: simulated streams
    // put frames exactly on the step times, which start + k / rate_hz misses by rounding.
    const auto it = std::lower_bound(frame_time_s.begin(), frame_time_s.end(), reference_s - k_time_tolerance_s);
    if (it == frame_time_s.end() || *it > out.end_s) break;  // no frame left before the pinch end
    if (*it - reference_s > options.max_frame_gap_s)
      fail("no camera frame within max_frame_gap_s = " + seconds(options.max_frame_gap_s) + " after " + seconds(reference_s) +
           " (the next is at " + seconds(*it) + ")");
    const int frame = static_cast<int>(it - frame_time_s.begin());
    if (!out.frame_index.empty() && out.frame_index.back() == frame)
      fail("rate_hz = " + detail::format_number(options.rate_hz) + " picks camera frame " + std::to_string(frame) + " (at " + seconds(*it) +
           ") twice: the camera is slower than the step rate");
    out.frame_index.push_back(frame);
    out.time_s.push_back(*it);
  }
  if (out.time_s.empty())
    fail("no camera frame between the pinch start " + seconds(out.start_s) + " and end " + seconds(out.end_s));

  out.fingertip_m.resize(3 * k_num_fingertips, out.size());
  if (fingertips.has_wrist()) out.wrist_pose.resize(out.time_s.size());
  for (int k = 0; k < out.size(); ++k)
    sample_fingertips(fingertips, out.time_s[static_cast<std::size_t>(k)], options.interpolation, out.fingertip_m.col(k),
                      fingertips.has_wrist() ? &out.wrist_pose[static_cast<std::size_t>(k)] : nullptr);
  return out;
}

/// align_demonstration on a loaded demonstration's own streams.
[[nodiscard]] inline AlignedDemonstration align_demonstration(const Demonstration& demo, const AlignmentOptions& options = {}) {
  return align_demonstration(demo.fingertips, demo.frames.time_s, demo.pinch, options);
}

}  // namespace hudor::retarget
