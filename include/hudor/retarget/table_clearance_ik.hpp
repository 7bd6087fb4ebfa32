#pragma once
// Fingertip IK that keeps the hand off the table: DampedLeastSquaresIk with the table rows of
// collision::CollisionConstraintRows (hand-table pairs only). The fingertips' rigid bodies (each tip
// and the distal link it is fixed to) are exempt: where they go is the targets' business, and
// pressing them on the table or on an object lying on it is the task. Every other link of the
// hand (palm, proximal and medial links) is held margin_m above the table.
//
// Why: a fingertip-only IK reaches low tip targets with the fingers curled up and their proximal
// links under the table top (2-3 cm in the retargeted paper-sliding demonstrations,
// docs/sim_tasks_gap.md); on a robot those links press into the table or the object first.
//
// The solver has the IK's solve(targets, seed[, bounds]) interface, so it drops into
// retarget_trajectory and pipeline::run_rollout. It holds its own
// collision workspace: one per thread (it is movable, not copyable).
//
// The one retarget/ header that needs FCL (collision/ is the stage before retarget/): it is usable
// with the hudor::collision target only.
//
//   TableClearanceIk<JacoAllegro> ik(collision::Table::halfspace({0, 0, 1}, 0.0));
//   auto result = ik.solve(targets, seed);   // result.clearance_m: the smallest link-table distance

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "hudor/collision/self_collision.hpp"
#include "hudor/collision/table.hpp"
#include "hudor/retarget/damped_least_squares_ik.hpp"
#include "hudor/retarget/error.hpp"

namespace hudor::retarget {

struct TableClearanceOptions {
  double margin_m = 0.005;         ///< the distance every non-exempt hand link keeps from the table
  bool exempt_fingertips = true;   ///< the tips' rigid bodies are not checked (see the file comment)
  /// The hand's palm (collision::SelfCollisionOptions::palm_link); unset: the model's (HandTraits).
  std::optional<std::string> palm_link;
};

template <class Robot, int MaxRows = 8>
  requires RobotModel<Robot> && collision::CollisionRobot<Robot>
class TableClearanceIk {
 public:
  using Rows = collision::CollisionConstraintRows<Robot, MaxRows>;
  using Solver = DampedLeastSquaresIk<Robot, double, Rows>;
  using Config = Configuration<Robot, double>;
  using Tips = TipPositions<Robot, double>;
  using Bounds = JointBounds<Robot, double>;
  using Result = IkResult<Robot, double>;

  /// Throws RetargetError for a margin that is negative or not finite, collision::CollisionError for
  /// an unknown palm link.
  explicit TableClearanceIk(const collision::Table& table, TableClearanceOptions options = {},
                            DampedLeastSquaresOptions<Robot> ik_options = {})
      : options_(checked(std::move(options))),
        model_(std::make_unique<const collision::SelfCollisionModel<Robot>>(collision_options(table, options_))),
        data_(std::make_unique<collision::SelfCollisionData<Robot>>(*model_)),
        solver_(std::move(ik_options), Rows(*model_, options_.margin_m)) {}

  TableClearanceIk(TableClearanceIk&&) noexcept = default;
  TableClearanceIk& operator=(TableClearanceIk&&) noexcept = default;
  TableClearanceIk(const TableClearanceIk&) = delete;
  TableClearanceIk& operator=(const TableClearanceIk&) = delete;
  ~TableClearanceIk() = default;

  const TableClearanceOptions& options() const { return options_; }
  const collision::SelfCollisionModel<Robot>& model() const { return *model_; }
  const Bounds& bounds() const { return solver_.bounds(); }

  /// As DampedLeastSquaresIk::solve; converged means the tips within tolerance and no checked
  /// link in the table (the margin itself is a soft goal).
  Result solve(const Tips& targets, const Config& seed) const { return solver_.solve(targets, seed); }
  Result solve(const Tips& targets, const Config& seed, const Bounds& bounds) const {
    return solver_.solve(targets, seed, bounds);
  }

  /// The smallest signed distance (m) of a checked link to the table at q (exact, FCL).
  double clearance_m(const Config& q) const {
    collision::compute_distances(*model_, *data_, q, std::numeric_limits<double>::infinity());
    return data_->min_distance();
  }

 private:
  static TableClearanceOptions checked(TableClearanceOptions options) {
    if (!(options.margin_m >= 0) || !std::isfinite(options.margin_m)) {
      std::ostringstream s;
      s << "TableClearanceOptions.margin_m = " << options.margin_m << " must be finite and not negative";
      throw RetargetError(s.str());
    }
    return options;
  }

  static collision::SelfCollisionOptions collision_options(const collision::Table& table, const TableClearanceOptions& options) {
    collision::SelfCollisionOptions o = collision::SelfCollisionOptions::for_robot<Robot>();
    if (options.palm_link) o.palm_link = *options.palm_link;
    o.table = table;
    o.check = {false, false, false, false, true};  // hand-table only
    if (options.exempt_fingertips)
      for (const auto& name : Robot::tip_names) o.table_exempt_links.emplace_back(name);
    return o;
  }

  TableClearanceOptions options_;
  std::unique_ptr<const collision::SelfCollisionModel<Robot>> model_;  // a stable address for the rows
  std::unique_ptr<collision::SelfCollisionData<Robot>> data_;           // clearance_m's workspace
  Solver solver_;
};

}  // namespace hudor::retarget
