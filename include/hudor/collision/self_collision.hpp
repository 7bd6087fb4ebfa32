#pragma once
// Self-collision and table distances of a robot model from its URDF collision primitives, for
// collision-aware IK: every pair of shapes not adjacent in the kinematic tree, its signed
// distance, witness points (root frame) and the distance's gradient with respect to q.
//
// Pinocchio-style: a const SelfCollisionModel (FCL geometries, the pair list; share it between
// threads) and a mutable SelfCollisionData per thread (poses, results). The per-query path
// allocates nothing of its own (FCL's GJK allocates its small support objects).
//
//   SelfCollisionOptions options = SelfCollisionOptions::for_robot<JacoAllegro>();  // its palm (HandTraits)
//   options.table = Table::halfspace({0, 0, 1}, 0.0);
//   SelfCollisionModel<JacoAllegro> model(options);
//   SelfCollisionData<JacoAllegro> data(model);
//   compute_distance_jacobians(model, data, q);   // data.distances[i], data.distance_jacobians.row(i)

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/collision/error.hpp"
#include "hudor/collision/shape_distance.hpp"
#include "hudor/collision/table.hpp"
#include "hudor/kinematics/collision_shape.hpp"
#include "hudor/kinematics/hand.hpp"
#include "hudor/kinematics/robot_model.hpp"

namespace hudor::collision {

/// What SelfCollisionModel needs of a robot model: links, their tree, collision primitives and
/// the pose of every link (root frame). Every generated model with collision geometry has them.
template <class Robot>
concept CollisionRobot =
    requires {
      { Robot::dof } -> std::convertible_to<int>;
      { Robot::num_links } -> std::convertible_to<int>;
      { Robot::link_names[0] } -> std::convertible_to<std::string_view>;
      { Robot::link_parents[0] } -> std::convertible_to<int>;
      { Robot::collision_shapes[0] } -> std::convertible_to<CollisionShape>;
      { Robot::collision_shapes.size() } -> std::convertible_to<std::size_t>;
    } &&
    requires(const Eigen::Matrix<double, Robot::dof, 1>& q,
             std::array<Eigen::Transform<double, 3, Eigen::Isometry>, Robot::num_links>& poses) {
      Robot::link_poses(q, poses);
    };

/// Optional joint metadata that gives analytic link Jacobians: the child link of each joint of q
/// and its type (URDF: the joint frame is the child link frame). The axes are taken from
/// Robot::joint_axes (in the child frame) when the model has them, else identified once from
/// link_poses. Without this metadata, or with mimic joints (a mimic joint's child is in no
/// joint_links entry), bodies and Jacobians come from link_poses alone (central differences).
template <class Robot>
concept HasJointLinks = requires {
  { Robot::joint_links[0] } -> std::convertible_to<int>;
  { Robot::joint_types[0] } -> std::convertible_to<JointType>;
};
template <class Robot>
concept HasJointAxes = requires {
  { Robot::joint_axes[0][0] } -> std::convertible_to<double>;
};

namespace internal {
template <class Robot>
constexpr int num_mimic_joints() {
  if constexpr (requires { Robot::num_mimic_joints; })
    return Robot::num_mimic_joints;
  else
    return 0;
}
template <class Robot>
inline constexpr bool analytic_jacobians = HasJointLinks<Robot> && num_mimic_joints<Robot>() == 0;
}  // namespace internal

/// The classes of pairs the IK treats (issue 3): fingers against each other, against the palm,
/// the hand against the arm, the arm against itself, and the hand against the table.
enum class PairKind : std::uint8_t { finger_finger, finger_palm, hand_arm, arm_arm, hand_table };
inline constexpr int k_num_pair_kinds = 5;

constexpr std::string_view to_string(PairKind kind) {
  switch (kind) {
    case PairKind::finger_finger: return "finger-finger";
    case PairKind::finger_palm: return "finger-palm";
    case PairKind::hand_arm: return "hand-arm";
    case PairKind::arm_arm: return "arm-arm";
    case PairKind::hand_table: return "hand-table";
  }
  return "?";
}

/// One checked pair. shape_b == -1 is the table.
struct CollisionPair {
  int shape_a = 0;  ///< index into Robot::collision_shapes
  int shape_b = 0;  ///< index into Robot::collision_shapes, or -1: the table
  int link_a = 0;   ///< link index of shape_a
  int link_b = -1;  ///< link index of shape_b, -1 for the table
  PairKind kind = PairKind::arm_arm;
};

/// Options of SelfCollisionModel.
struct SelfCollisionOptions {
  /// The hand's palm: links below it are fingers (one per moving child branch), the palm link
  /// and links fixed below it are the palm, all links above it (even rigid ones) the arm.
  /// Empty (the default): no hand, every self pair is arm-arm and every shape off the root body
  /// meets the table. for_robot() takes the model's (HandTraits).
  std::string palm_link;
  /// Checked against the hand's shapes (or, without a hand, every shape not on the root body).
  std::optional<Table> table;
  /// Further link pairs never to check (by link name), e.g. parts that touch by design
  /// (HandTraits::excluded_link_pairs).
  std::vector<std::pair<std::string, std::string>> excluded_link_pairs;
  /// Links (by name) whose rigid body, the link and every link fixed to it, is never checked
  /// against the table: e.g. the fingertips (with the distal links they are fixed to), whose
  /// contact with the table or with an object lying on it is the task's (their targets decide it).
  std::vector<std::string> table_exempt_links;
  /// Which kinds to check, indexed by PairKind.
  std::array<bool, k_num_pair_kinds> check{true, true, true, true, true};
  /// Pairs whose bounding capsules are farther apart than this are not given to FCL: their
  /// distance is the capsules' distance, a lower bound (PairResult::exact false). Infinity: all
  /// exact. The IK needs exact distances only below its margin.
  double distance_cutoff_m = std::numeric_limits<double>::infinity();
  DistanceSettings distance;

  /// For a robot without a hand (e.g. the JACO alone): no palm, no exclusions (the defaults).
  static SelfCollisionOptions without_hand() { return {}; }
  /// The model's hand: its palm and its excluded link pairs (HandTraits<Robot>).
  template <class Robot>
  static SelfCollisionOptions for_robot() {
    SelfCollisionOptions o;
    o.palm_link = std::string(HandTraits<Robot>::palm_link);
    for (const LinkPair& p : HandTraits<Robot>::excluded_link_pairs) o.excluded_link_pairs.emplace_back(p.a, p.b);
    return o;
  }
};

/// The distance of one pair; exact false: the bounding capsules' lower bound (beyond the cutoff).
struct PairResult : PairDistance {
  bool exact = true;
};

template <CollisionRobot Robot>
class SelfCollisionModel {
 public:
  static constexpr int dof = Robot::dof;
  static constexpr int num_links = Robot::num_links;
  static constexpr int num_shapes = static_cast<int>(Robot::collision_shapes.size());

  /// Builds the FCL geometries and the pair list; throws CollisionError for an unknown link name.
  explicit SelfCollisionModel(SelfCollisionOptions options = SelfCollisionOptions::for_robot<Robot>()) : options_(std::move(options)) {
    find_bodies();
    classify_links();
    build_geometry();
    build_pairs();
  }

  const SelfCollisionOptions& options() const { return options_; }
  const std::vector<CollisionPair>& pairs() const { return pairs_; }
  /// Rigid body of a link: links joined by fixed joints share one.
  int body_of_link(int link) const { return body_[static_cast<std::size_t>(link)]; }
  /// Finger of a link (0.. in order of the palm's children), -1 for the palm body, -2 for the arm.
  int finger_of_link(int link) const { return finger_[static_cast<std::size_t>(link)]; }
  int num_fingers() const { return num_fingers_; }
  /// Axis of joint j of q in its child link's frame (analytic Jacobians only).
  const Eigen::Vector3d& joint_axis(int joint) const { return joint_axes_[static_cast<std::size_t>(joint)]; }
  /// Whether joint j of q moves link k.
  bool moves(int joint, int link) const {
    return moved_by_[static_cast<std::size_t>(link)][static_cast<std::size_t>(joint)];
  }
  /// Index of a link by name, or -1.
  static int link_index(std::string_view name) {
    for (int k = 0; k < num_links; ++k)
      if (Robot::link_names[static_cast<std::size_t>(k)] == name) return k;
    return -1;
  }

  // Prepared once, read by the queries.
  const fcl::CollisionGeometryd& geometry(int shape) const { return *geometries_[static_cast<std::size_t>(shape)]; }
  const Eigen::Isometry3d& shape_in_link(int shape) const { return shape_in_link_[static_cast<std::size_t>(shape)]; }
  const BoundingCapsule& bounding(int shape) const { return bounding_[static_cast<std::size_t>(shape)]; }
  const fcl::CollisionGeometryd* table_geometry() const { return table_geometry_.get(); }
  const BoundingCapsule& table_bounding() const { return table_bounding_; }

 private:
  using Poses = std::array<Eigen::Isometry3d, num_links>;

  static constexpr std::size_t idx(int i) { return static_cast<std::size_t>(i); }

  // Whether link k hangs from its parent by a fixed joint (so both are one rigid body).
  void find_bodies() {
    std::array<bool, num_links> rigid{};
    if constexpr (internal::analytic_jacobians<Robot>) {
      rigid.fill(true);
      for (int j = 0; j < dof; ++j) rigid[idx(Robot::joint_links[idx(j)])] = false;
      find_joint_axes();
    } else {
      // Without joint metadata: a link is rigid on its parent if their relative pose does not
      // change between three configurations.
      rigid.fill(true);
      Poses reference, other;
      Eigen::Matrix<double, dof, 1> q = Eigen::Matrix<double, dof, 1>::Zero();
      Robot::link_poses(q, reference);
      for (int sample = 1; sample <= 2; ++sample) {
        for (int j = 0; j < dof; ++j) q(j) = std::sin(1.3 * sample + 0.7 * j + 0.1);
        Robot::link_poses(q, other);
        for (int k = 0; k < num_links; ++k) {
          const int p = Robot::link_parents[idx(k)];
          if (p < 0) continue;
          const Eigen::Isometry3d a = reference[idx(p)].inverse() * reference[idx(k)];
          const Eigen::Isometry3d b = other[idx(p)].inverse() * other[idx(k)];
          if (!a.matrix().isApprox(b.matrix(), 1e-10)) rigid[idx(k)] = false;
        }
      }
    }
    // Links are not necessarily listed parent first: resolve each body by walking up.
    for (int k = 0; k < num_links; ++k) {
      int r = k;
      while (rigid[idx(r)] && Robot::link_parents[idx(r)] >= 0) r = Robot::link_parents[idx(r)];
      body_[idx(k)] = r;  // a body is named by its top link
    }
    for (int k = 0; k < num_links; ++k) {
      int a = k;
      std::bitset<dof> moved;
      while (Robot::link_parents[idx(a)] >= 0) {
        if (!rigid[idx(a)]) moved |= moving_joints_of(a);
        a = Robot::link_parents[idx(a)];
      }
      moved_by_[idx(k)] = moved;
    }
  }

  // The joints of q whose child is link k (one, or several with mimic joints folded away).
  std::bitset<dof> moving_joints_of(int link) const {
    std::bitset<dof> out;
    if constexpr (internal::analytic_jacobians<Robot>) {
      for (int j = 0; j < dof; ++j)
        if (Robot::joint_links[idx(j)] == link) out.set(idx(j));
    } else {
      // Numerically: the joints that change the link's pose relative to its parent.
      Poses base, moved;
      const Eigen::Matrix<double, dof, 1> q = sample_configuration();
      Robot::link_poses(q, base);
      const int p = Robot::link_parents[idx(link)];
      const Eigen::Isometry3d rel = base[idx(p)].inverse() * base[idx(link)];
      for (int j = 0; j < dof; ++j) {
        Eigen::Matrix<double, dof, 1> qj = q;
        qj(j) += 0.5;
        Robot::link_poses(qj, moved);
        if (!rel.matrix().isApprox((moved[idx(p)].inverse() * moved[idx(link)]).matrix(), 1e-10)) out.set(idx(j));
      }
    }
    return out;
  }

  // Each joint's axis in its child link's frame: from the model, or from the relative pose of
  // child and parent before and after a 0.1 rad (m) step of the joint alone.
  void find_joint_axes() {
    if constexpr (HasJointAxes<Robot>) {
      for (int j = 0; j < dof; ++j) {
        const auto& a = Robot::joint_axes[idx(j)];
        joint_axes_[idx(j)] = Eigen::Vector3d(a[0], a[1], a[2]).normalized();
      }
    } else if constexpr (HasJointLinks<Robot>) {
      constexpr double step = 0.1;
      const Eigen::Matrix<double, dof, 1> q = sample_configuration();
      Poses before, after;
      Robot::link_poses(q, before);
      for (int j = 0; j < dof; ++j) {
        Eigen::Matrix<double, dof, 1> qj = q;
        qj(j) += step;
        Robot::link_poses(qj, after);
        const int c = Robot::joint_links[idx(j)];
        const int p = Robot::link_parents[idx(c)];
        const Eigen::Isometry3d r0 = before[idx(p)].inverse() * before[idx(c)];
        const Eigen::Isometry3d r1 = after[idx(p)].inverse() * after[idx(c)];
        if (Robot::joint_types[idx(j)] == JointType::prismatic) {
          joint_axes_[idx(j)] = (r0.linear().transpose() * (r1.translation() - r0.translation())).normalized();
        } else {
          const Eigen::AngleAxisd turn(r0.linear().transpose() * r1.linear());
          joint_axes_[idx(j)] = turn.axis();  // turned by +step about the axis: angle step > 0
        }
      }
    }
  }

  static Eigen::Matrix<double, dof, 1> sample_configuration() {
    Eigen::Matrix<double, dof, 1> q;
    for (int j = 0; j < dof; ++j) q(j) = std::sin(2.1 + 0.9 * j);
    return q;
  }

  // The body's parent body, skipping bodies that carry no shape (they cannot separate the two).
  int collision_parent_body(int body, const std::vector<bool>& has_shape) const {
    int p = Robot::link_parents[idx(body)];
    while (p >= 0) {
      const int pb = body_[idx(p)];
      if (has_shape[idx(pb)]) return pb;
      p = Robot::link_parents[idx(pb)];
    }
    return -1;
  }

  void classify_links() {
    finger_.fill(-2);
    if (options_.palm_link.empty()) return;
    const int palm = link_index(options_.palm_link);
    if (palm < 0)
      throw CollisionError("SelfCollisionOptions.palm_link: '" + options_.palm_link +
                           "' is not a link of the model (set it to \"\" for a robot without a hand)");
    const int palm_body = body_[idx(palm)];
    std::vector<int> finger_of_body(idx(num_links), -3);  // -3: not yet known
    for (int k = 0; k < num_links; ++k) {
      // The hand is the palm and the links below it; links above it (even rigid ones, like a
      // wrist flange) are the arm.
      int a = k;
      while (a >= 0 && a != palm) a = Robot::link_parents[idx(a)];
      if (a < 0) continue;
      // Walk up bodies; the body just below the palm body names the finger.
      int b = body_[idx(k)];
      int below = -1;
      while (b != palm_body) {
        below = b;
        b = body_[idx(Robot::link_parents[idx(b)])];
      }
      if (below < 0) {
        finger_[idx(k)] = -1;  // rigid on the palm
        continue;
      }
      if (finger_of_body[idx(below)] == -3) finger_of_body[idx(below)] = num_fingers_++;
      finger_[idx(k)] = finger_of_body[idx(below)];
    }
  }

  void build_geometry() {
    for (int s = 0; s < num_shapes; ++s) {
      const CollisionShape& shape = Robot::collision_shapes[idx(s)];
      if (shape.link < 0 || shape.link >= num_links) {
        std::ostringstream m;
        m << "collision_shapes[" << s << "].link = " << shape.link << " is not a link index (0.." << num_links - 1
          << ")";
        throw CollisionError(m.str());
      }
      geometries_[idx(s)] = make_geometry(shape);
      shape_in_link_[idx(s)] = shape_pose_in_link(shape);
      bounding_[idx(s)] = bounding_capsule(shape);
    }
    if (options_.table) {
      table_geometry_ = make_table_geometry(*options_.table);
      if (options_.table->kind == Table::Kind::box) {
        const Eigen::Vector3d& z = options_.table->size_m;
        table_bounding_ = bounding_capsule({ShapeType::box, 0, {z(0), z(1), z(2)}, {0, 0, 0}, {1, 0, 0, 0, 1, 0, 0, 0, 1}});
      }
    }
  }

  PairKind kind_of(int link_a, int link_b) const {
    const int fa = finger_[idx(link_a)], fb = finger_[idx(link_b)];
    if (fa >= 0 && fb >= 0) return PairKind::finger_finger;
    if ((fa >= 0 && fb == -1) || (fa == -1 && fb >= 0)) return PairKind::finger_palm;
    if (fa == -2 && fb == -2) return PairKind::arm_arm;
    return PairKind::hand_arm;
  }

  void build_pairs() {
    std::vector<bool> has_shape(idx(num_links), false);
    for (const CollisionShape& s : Robot::collision_shapes) has_shape[idx(body_[idx(s.link)])] = true;
    std::vector<std::pair<int, int>> excluded;
    for (const auto& [a, b] : options_.excluded_link_pairs) {
      const int la = link_index(a), lb = link_index(b);
      if (la < 0 || lb < 0)
        throw CollisionError("SelfCollisionOptions.excluded_link_pairs: '" + (la < 0 ? a : b) +
                             "' is not a link of the model");
      excluded.emplace_back(la, lb);
    }
    auto is_excluded = [&](int la, int lb) {
      return std::any_of(excluded.begin(), excluded.end(), [&](const std::pair<int, int>& e) {
        return (e.first == la && e.second == lb) || (e.first == lb && e.second == la);
      });
    };
    for (int a = 0; a < num_shapes; ++a) {
      for (int b = a + 1; b < num_shapes; ++b) {
        const int la = Robot::collision_shapes[idx(a)].link, lb = Robot::collision_shapes[idx(b)].link;
        const int ba = body_[idx(la)], bb = body_[idx(lb)];
        if (ba == bb) continue;  // one rigid body
        if (collision_parent_body(ba, has_shape) == bb || collision_parent_body(bb, has_shape) == ba) continue;
        if (is_excluded(la, lb)) continue;
        const PairKind kind = kind_of(la, lb);
        if (!options_.check[idx(static_cast<int>(kind))]) continue;
        pairs_.push_back({a, b, la, lb, kind});
      }
    }
    std::vector<bool> table_exempt(idx(num_links), false);
    for (const std::string& name : options_.table_exempt_links) {
      const int link = link_index(name);
      if (link < 0) throw CollisionError("SelfCollisionOptions.table_exempt_links: '" + name + "' is not a link of the model");
      for (int k = 0; k < num_links; ++k)
        if (body_[idx(k)] == body_[idx(link)]) table_exempt[idx(k)] = true;
    }
    if (options_.table && options_.check[idx(static_cast<int>(PairKind::hand_table))]) {
      const int root_body = body_[idx(root_link())];
      for (int a = 0; a < num_shapes; ++a) {
        const int la = Robot::collision_shapes[idx(a)].link;
        if (table_exempt[idx(la)]) continue;
        const bool hand = finger_[idx(la)] != -2;
        if (options_.palm_link.empty() ? body_[idx(la)] != root_body : hand)
          pairs_.push_back({a, -1, la, -1, PairKind::hand_table});
      }
    }
  }

  static int root_link() {
    for (int k = 0; k < num_links; ++k)
      if (Robot::link_parents[idx(k)] < 0) return k;
    return 0;
  }

  SelfCollisionOptions options_;
  std::array<int, num_links> body_{};
  std::array<int, num_links> finger_{};
  int num_fingers_ = 0;
  std::array<std::bitset<dof>, num_links> moved_by_{};
  std::array<Eigen::Vector3d, dof> joint_axes_{};
  std::array<std::shared_ptr<fcl::CollisionGeometryd>, num_shapes> geometries_{};
  std::array<Eigen::Isometry3d, num_shapes> shape_in_link_{};
  std::array<BoundingCapsule, num_shapes> bounding_{};
  std::shared_ptr<fcl::CollisionGeometryd> table_geometry_;
  BoundingCapsule table_bounding_;
  std::vector<CollisionPair> pairs_;
};

/// Per-thread workspace and results of the queries on one SelfCollisionModel.
template <CollisionRobot Robot>
struct SelfCollisionData {
  static constexpr int dof = Robot::dof;
  using LinkJacobian = Eigen::Matrix<double, 6, dof>;  // rows 0-2 linear at the link origin, 3-5 angular

  explicit SelfCollisionData(const SelfCollisionModel<Robot>& model)
      : distances(model.pairs().size()),
        distance_jacobians(Eigen::Matrix<double, Eigen::Dynamic, dof>::Zero(
            static_cast<Eigen::Index>(model.pairs().size()), dof)) {}

  std::array<Eigen::Isometry3d, Robot::num_links> link_poses;   ///< root frame, at the last q
  std::array<Eigen::Isometry3d, SelfCollisionModel<Robot>::num_shapes> shape_poses;  ///< root frame
  std::vector<PairResult> distances;  ///< one per model.pairs(), same order
  int closest_pair = -1;              ///< index of the smallest distance, -1 without pairs
  /// Row i: d distances[i] / dq (1/m per rad); filled by compute_distance_jacobians.
  Eigen::Matrix<double, Eigen::Dynamic, dof> distance_jacobians;
  /// Frame Jacobian of every link at its origin (root frame); filled by compute_link_jacobians.
  std::array<LinkJacobian, Robot::num_links> link_jacobians;
  std::array<Eigen::Isometry3d, Robot::num_links> scratch_plus, scratch_minus;  // finite differences

  /// The smallest distance (m), +infinity without pairs.
  double min_distance() const {
    return closest_pair < 0 ? std::numeric_limits<double>::infinity()
                            : distances[static_cast<std::size_t>(closest_pair)].distance_m;
  }
  /// Whether any checked pair is closer than margin_m (0: in contact).
  bool in_collision(double margin_m = 0) const { return min_distance() < margin_m; }
};

namespace internal {

// The capsule-capsule distance: a lower bound of the shapes' distance.
inline PairResult capsule_bound(const BoundingCapsule& a, const Eigen::Isometry3d& ta, const BoundingCapsule& b,
                                const Eigen::Isometry3d& tb) {
  const Eigen::Vector3d ha = ta.linear() * a.half_axis, hb = tb.linear() * b.half_axis;
  PairResult out;
  Eigen::Vector3d ca, cb;
  const double axes = segment_distance(ta.translation() - ha, ta.translation() + ha, tb.translation() - hb,
                                       tb.translation() + hb, ca, cb);
  out.distance_m = axes - a.radius_m - b.radius_m;
  out.normal = axes > 0 ? Eigen::Vector3d((cb - ca) / axes) : Eigen::Vector3d::UnitX();
  out.point_a = ca + a.radius_m * out.normal;
  out.point_b = cb - b.radius_m * out.normal;
  out.exact = false;
  return out;
}

template <CollisionRobot Robot>
PairResult pair_distance(const SelfCollisionModel<Robot>& model, const SelfCollisionData<Robot>& data,
                         const CollisionPair& pair, double cutoff_m) {
  const auto& opts = model.options();
  const Eigen::Isometry3d& ta = data.shape_poses[static_cast<std::size_t>(pair.shape_a)];
  PairResult out;
  if (pair.shape_b < 0) {
    const Table& table = *opts.table;
    if (table.kind == Table::Kind::box && std::isfinite(cutoff_m)) {
      const PairResult bound = capsule_bound(model.bounding(pair.shape_a), ta, model.table_bounding(), table.pose);
      if (bound.distance_m > cutoff_m) return bound;
    }
    static_cast<PairDistance&>(out) =
        distance_to_table(Robot::collision_shapes[static_cast<std::size_t>(pair.shape_a)], model.geometry(pair.shape_a),
                          ta, table, model.table_geometry(), opts.distance);
    return out;
  }
  const Eigen::Isometry3d& tb = data.shape_poses[static_cast<std::size_t>(pair.shape_b)];
  if (std::isfinite(cutoff_m)) {
    const PairResult bound = capsule_bound(model.bounding(pair.shape_a), ta, model.bounding(pair.shape_b), tb);
    if (bound.distance_m > cutoff_m) return bound;
  }
  static_cast<PairDistance&>(out) =
      distance(model.geometry(pair.shape_a), ta, model.geometry(pair.shape_b), tb, opts.distance);
  return out;
}

inline Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

}  // namespace internal

/// Link poses, shape poses and every pair's signed distance and witness points at q. Pairs whose
/// bounding capsules are farther apart than cutoff_m get that lower bound instead (exact false).
template <CollisionRobot Robot, class Derived>
void compute_distances(const SelfCollisionModel<Robot>& model, SelfCollisionData<Robot>& data,
                       const Eigen::MatrixBase<Derived>& q, double cutoff_m) {
  static_assert(Derived::RowsAtCompileTime == Robot::dof || Derived::RowsAtCompileTime == Eigen::Dynamic,
                "q must have Robot::dof rows");
  const Eigen::Matrix<double, Robot::dof, 1> qd = q.template cast<double>();
  Robot::link_poses(qd, data.link_poses);
  for (int s = 0; s < SelfCollisionModel<Robot>::num_shapes; ++s) {
    const auto si = static_cast<std::size_t>(s);
    data.shape_poses[si] = data.link_poses[static_cast<std::size_t>(Robot::collision_shapes[si].link)] *
                           model.shape_in_link(s);
  }
  data.closest_pair = -1;
  double best = std::numeric_limits<double>::infinity();
  const auto& pairs = model.pairs();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    data.distances[i] = internal::pair_distance(model, data, pairs[i], cutoff_m);
    if (data.distances[i].distance_m < best) {
      best = data.distances[i].distance_m;
      data.closest_pair = static_cast<int>(i);
    }
  }
}

/// compute_distances with the model's distance_cutoff_m.
template <CollisionRobot Robot, class Derived>
void compute_distances(const SelfCollisionModel<Robot>& model, SelfCollisionData<Robot>& data,
                       const Eigen::MatrixBase<Derived>& q) {
  compute_distances(model, data, q, model.options().distance_cutoff_m);
}

/// Frame Jacobians of every link at q (data.link_jacobians); analytic with HasJointLinks,
/// else central differences of link_poses. Also refreshes data.link_poses.
template <CollisionRobot Robot, class Derived>
void compute_link_jacobians(const SelfCollisionModel<Robot>& model, SelfCollisionData<Robot>& data,
                            const Eigen::MatrixBase<Derived>& q) {
  constexpr int dof = Robot::dof;
  const Eigen::Matrix<double, dof, 1> qd = q.template cast<double>();
  Robot::link_poses(qd, data.link_poses);
  if constexpr (internal::analytic_jacobians<Robot>) {
    for (int k = 0; k < Robot::num_links; ++k) {
      auto& jac = data.link_jacobians[static_cast<std::size_t>(k)];
      jac.setZero();
      const Eigen::Vector3d origin = data.link_poses[static_cast<std::size_t>(k)].translation();
      for (int j = 0; j < dof; ++j) {
        if (!model.moves(j, k)) continue;
        const auto& child = data.link_poses[static_cast<std::size_t>(Robot::joint_links[static_cast<std::size_t>(j)])];
        const Eigen::Vector3d axis = child.linear() * model.joint_axis(j);
        if (Robot::joint_types[static_cast<std::size_t>(j)] == JointType::prismatic) {
          jac.col(j).template head<3>() = axis;
        } else {
          jac.col(j).template head<3>() = axis.cross(origin - child.translation());
          jac.col(j).template tail<3>() = axis;
        }
      }
    }
  } else {
    constexpr double h = 1e-6;  // rad or m: central differences err by O(h^2)
    Eigen::Matrix<double, dof, 1> qs = qd;
    for (int j = 0; j < dof; ++j) {
      qs(j) = qd(j) + h;
      Robot::link_poses(qs, data.scratch_plus);
      qs(j) = qd(j) - h;
      Robot::link_poses(qs, data.scratch_minus);
      qs(j) = qd(j);
      for (std::size_t k = 0; k < static_cast<std::size_t>(Robot::num_links); ++k) {
        const auto& p = data.scratch_plus[k];
        const auto& m = data.scratch_minus[k];
        data.link_jacobians[k].col(j).template head<3>() = (p.translation() - m.translation()) / (2 * h);
        data.link_jacobians[k].col(j).template tail<3>() =
            internal::rotation_log(p.linear() * m.linear().transpose()) / (2 * h);
      }
    }
  }
}

/// Jacobian (3 x dof, root frame) of a point rigidly attached to link at its current root-frame
/// position point_m. Needs compute_link_jacobians at the same q.
template <CollisionRobot Robot, class Derived>
void point_jacobian(const SelfCollisionData<Robot>& data, int link, const Eigen::Vector3d& point_m,
                    Eigen::MatrixBase<Derived> const& jacobian_out) {
  auto& jac = const_cast<Eigen::MatrixBase<Derived>&>(jacobian_out);
  const auto& lj = data.link_jacobians[static_cast<std::size_t>(link)];
  const Eigen::Vector3d r = point_m - data.link_poses[static_cast<std::size_t>(link)].translation();
  // v_p = v_o + w x r = v_o - [r]x w
  Eigen::Matrix3d r_cross;
  r_cross << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  jac = lj.template topRows<3>() - r_cross * lj.template bottomRows<3>();
}

/// d distance / dq of pair i (1 x dof): normal . (J_b(point_b) - J_a(point_a)). Needs
/// compute_distances and compute_link_jacobians at the same q.
template <CollisionRobot Robot, class Derived>
void distance_jacobian(const SelfCollisionModel<Robot>& model, const SelfCollisionData<Robot>& data,
                       std::size_t pair_index, Eigen::MatrixBase<Derived> const& gradient_out) {
  auto& g = const_cast<Eigen::MatrixBase<Derived>&>(gradient_out);
  const CollisionPair& pair = model.pairs()[pair_index];
  const PairResult& d = data.distances[pair_index];
  // n . v_p = n . v_o + (r x n) . w for a point p = o + r on a link; the table does not move.
  auto along = [&](int link, const Eigen::Vector3d& point) {
    const auto& lj = data.link_jacobians[static_cast<std::size_t>(link)];
    const Eigen::Vector3d r = point - data.link_poses[static_cast<std::size_t>(link)].translation();
    return (d.normal.transpose() * lj.template topRows<3>() + r.cross(d.normal).transpose() * lj.template bottomRows<3>())
        .eval();
  };
  g = -along(pair.link_a, d.point_a);
  if (pair.link_b >= 0) g += along(pair.link_b, d.point_b);
}

/// compute_distances, then every pair's gradient in data.distance_jacobians; rows of pairs at
/// or beyond max_distance_m are left zero (they do not constrain the IK).
template <CollisionRobot Robot, class Derived>
void compute_distance_jacobians(const SelfCollisionModel<Robot>& model, SelfCollisionData<Robot>& data,
                                const Eigen::MatrixBase<Derived>& q,
                                double max_distance_m = std::numeric_limits<double>::infinity()) {
  compute_distances(model, data, q);
  compute_link_jacobians(model, data, q);
  for (std::size_t i = 0; i < model.pairs().size(); ++i) {
    auto row = data.distance_jacobians.row(static_cast<Eigen::Index>(i));
    if (data.distances[i].distance_m < max_distance_m) {
      distance_jacobian(model, data, i, row);
    } else {
      row.setZero();
    }
  }
}

/// Penalty 0.5 sum (margin - d_i)^2 over pairs closer than margin_m, and its gradient (dof).
template <CollisionRobot Robot, class Derived, class GradientDerived>
double collision_penalty(const SelfCollisionModel<Robot>& model, SelfCollisionData<Robot>& data,
                         const Eigen::MatrixBase<Derived>& q, double margin_m,
                         Eigen::MatrixBase<GradientDerived> const& gradient_out) {
  auto& grad = const_cast<Eigen::MatrixBase<GradientDerived>&>(gradient_out);
  compute_distances(model, data, q);
  grad.setZero();
  double penalty = 0;
  bool jacobians_ready = false;
  Eigen::Matrix<double, 1, Robot::dof> row;
  for (std::size_t i = 0; i < model.pairs().size(); ++i) {
    const double violation = margin_m - data.distances[i].distance_m;
    if (violation <= 0) continue;
    if (!jacobians_ready) {
      compute_link_jacobians(model, data, q);
      jacobians_ready = true;
    }
    penalty += 0.5 * violation * violation;
    distance_jacobian(model, data, i, row);
    grad -= violation * row.transpose();
  }
  return penalty;
}

/// The collision term of retarget::DampedLeastSquaresIk: up to MaxRows rows for the closest
/// pairs below margin_m, residual margin - d and row d d / dq. Holds its own workspace: a term
/// (and a copy of it) must not be shared between threads.
template <CollisionRobot Robot, int MaxRows>
class CollisionConstraintRows {
 public:
  static constexpr int max_rows = MaxRows;

  CollisionConstraintRows(const SelfCollisionModel<Robot>& model, double margin_m)
      : model_(&model), margin_m_(margin_m), data_(std::make_unique<SelfCollisionData<Robot>>(model)) {}
  // A copy gets its own workspace, so copies can run in different threads.
  CollisionConstraintRows(const CollisionConstraintRows& other)
      : CollisionConstraintRows(*other.model_, other.margin_m_) {}
  CollisionConstraintRows& operator=(const CollisionConstraintRows& other) {
    if (this != &other) *this = CollisionConstraintRows(other);
    return *this;
  }
  CollisionConstraintRows(CollisionConstraintRows&&) noexcept = default;
  CollisionConstraintRows& operator=(CollisionConstraintRows&&) noexcept = default;
  ~CollisionConstraintRows() = default;

  double margin_m() const { return margin_m_; }

  /// Fills r and jac (unused rows zero) and returns the smallest distance (m; a lower bound
  /// when it is beyond the margin).
  double rows(const Eigen::Matrix<double, Robot::dof, 1>& q, Eigen::Matrix<double, MaxRows, 1>& r,
              Eigen::Matrix<double, MaxRows, Robot::dof>& jac) const {
    SelfCollisionData<Robot>& data = *data_;
    // Pairs beyond the margin give no row: their bounds suffice.
    compute_distances(*model_, data, q, std::min(model_->options().distance_cutoff_m, margin_m_));
    r.setZero();
    jac.setZero();
    // The MaxRows smallest distances below the margin, by insertion into a sorted array.
    std::array<int, MaxRows> chosen{};
    int n = 0;
    for (std::size_t i = 0; i < model_->pairs().size(); ++i) {
      const double d = data.distances[i].distance_m;
      if (d >= margin_m_) continue;
      int pos = n < MaxRows ? n++ : MaxRows;
      if (pos == MaxRows) {
        if (d >= data.distances[static_cast<std::size_t>(chosen[MaxRows - 1])].distance_m) continue;
        pos = MaxRows - 1;
      }
      while (pos > 0 && data.distances[static_cast<std::size_t>(chosen[static_cast<std::size_t>(pos - 1)])].distance_m > d) {
        chosen[static_cast<std::size_t>(pos)] = chosen[static_cast<std::size_t>(pos - 1)];
        --pos;
      }
      chosen[static_cast<std::size_t>(pos)] = static_cast<int>(i);
    }
    if (n > 0) compute_link_jacobians(*model_, data, q);
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(chosen[static_cast<std::size_t>(k)]);
      r(k) = margin_m_ - data.distances[i].distance_m;
      distance_jacobian(*model_, data, i, jac.row(k));
    }
    return data.min_distance();
  }

  const SelfCollisionData<Robot>& data() const { return *data_; }

 private:
  const SelfCollisionModel<Robot>* model_;
  double margin_m_;
  std::unique_ptr<SelfCollisionData<Robot>> data_;  // mutable workspace, one per copy
};

}  // namespace hudor::collision
