#pragma once
// orocos-kdl's view of a URDF (through kdl_parser), driven by a generated RobotModel's q: the
// independent reference of the kinematics tests. KDL has no mimic joints; a mimic joint is an
// ordinary KDL joint here, set from its leader, and its Jacobian column is folded into the leader's
// by the chain rule.

#include <deque>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <hudor/kinematics/robot_model.hpp>

namespace hudor::test {

inline Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.linear()(i, j) = f.M(i, j);
    t.translation()(i) = f.p(i);
  }
  return t;
}

template <RobotModel Robot>
class KdlReference {
 public:
  explicit KdlReference(const std::string& urdf) {
    if (!kdl_parser::treeFromFile(urdf, tree_)) throw std::runtime_error("kdl_parser cannot read " + urdf);
    for (int i = 0; i < Robot::dof; ++i) drive_.emplace(std::string(Robot::joint_names[i]), Drive{i, 1.0, 0.0});
    for (int i = 0; i < Robot::num_mimic_joints; ++i)
      drive_.emplace(std::string(Robot::mimic_joint_names[i]),
                     Drive{Robot::mimic_leaders[i], Robot::mimic_multipliers[i], Robot::mimic_offsets[i]});
    for (int t = 0; t < Robot::num_tips; ++t) {
      KDL::Chain& chain = chains_.emplace_back();
      if (!tree_.getChain(std::string(Robot::root_link), std::string(Robot::tip_names[t]), chain))
        throw std::runtime_error("KDL: no chain to " + std::string(Robot::tip_names[t]));
      fk_.push_back(std::make_unique<KDL::ChainFkSolverPos_recursive>(chain));
      jac_.push_back(std::make_unique<KDL::ChainJntToJacSolver>(chain));
      std::vector<Drive> drives;
      for (const KDL::Segment& s : chain.segments)
        if (s.getJoint().getType() != KDL::Joint::None) drives.push_back(drive_of(s.getJoint().getName()));
      chain_drives_.push_back(drives);
    }
    tree_drives_.resize(tree_.getNrOfJoints());
    for (const auto& [name, element] : tree_.getSegments()) {
      const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
      if (j.getType() != KDL::Joint::None) tree_drives_[GetTreeElementQNr(element)] = drive_of(j.getName());
    }
    tree_fk_ = std::make_unique<KDL::TreeFkSolverPos_recursive>(tree_);
  }

  /// Pose of tip `tip` from ChainFkSolverPos_recursive.
  Eigen::Isometry3d tip_pose(const Configuration<Robot>& q, int tip) {
    KDL::Frame f;
    if (fk_[tip]->JntToCart(chain_q(q, tip), f) < 0) throw std::runtime_error("KDL ChainFkSolverPos failed");
    return to_eigen(f);
  }

  /// 6 x dof frame Jacobian of tip `tip` from ChainJntToJacSolver (reference point: the tip origin).
  FrameJacobian<Robot> tip_frame_jacobian(const Configuration<Robot>& q, int tip) {
    KDL::Jacobian j(chains_[tip].getNrOfJoints());
    if (jac_[tip]->JntToJac(chain_q(q, tip), j) < 0) throw std::runtime_error("KDL ChainJntToJacSolver failed");
    FrameJacobian<Robot> out = FrameJacobian<Robot>::Zero();
    for (unsigned k = 0; k < j.columns(); ++k) {
      const Drive& d = chain_drives_[tip][k];
      for (int r = 0; r < 6; ++r) out(r, d.q_index) += d.multiplier * j(r, k);
    }
    return out;
  }

  /// Pose of any link from TreeFkSolverPos_recursive.
  Eigen::Isometry3d link_pose(const Configuration<Robot>& q, const std::string& link) {
    KDL::JntArray x(tree_.getNrOfJoints());
    for (unsigned i = 0; i < tree_drives_.size(); ++i) x(i) = value(tree_drives_[i], q);
    KDL::Frame f;
    if (tree_fk_->JntToCart(x, f, link) < 0) throw std::runtime_error("KDL TreeFkSolverPos failed for " + link);
    // TreeFkSolverPos is relative to the tree's root; the model's root may be below it.
    KDL::Frame root;
    if (std::string(Robot::root_link) != GetTreeElementSegment(tree_.getRootSegment()->second).getName()) {
      if (tree_fk_->JntToCart(x, root, std::string(Robot::root_link)) < 0) throw std::runtime_error("KDL root");
      f = root.Inverse() * f;
    }
    return to_eigen(f);
  }

 private:
  struct Drive {
    int q_index;
    double multiplier;
    double offset;
  };

  Drive drive_of(const std::string& joint) const {
    auto it = drive_.find(joint);
    if (it == drive_.end()) throw std::runtime_error("KDL joint " + joint + " is not in the model");
    return it->second;
  }

  static double value(const Drive& d, const Configuration<Robot>& q) { return d.multiplier * q[d.q_index] + d.offset; }

  KDL::JntArray chain_q(const Configuration<Robot>& q, int tip) const {
    KDL::JntArray x(chains_[tip].getNrOfJoints());
    for (unsigned k = 0; k < x.rows(); ++k) x(k) = value(chain_drives_[tip][k], q);
    return x;
  }

  KDL::Tree tree_;
  std::map<std::string, Drive> drive_;
  std::deque<KDL::Chain> chains_;  // stable addresses: the solvers keep references
  std::vector<std::unique_ptr<KDL::ChainFkSolverPos_recursive>> fk_;
  std::vector<std::unique_ptr<KDL::ChainJntToJacSolver>> jac_;
  std::vector<std::vector<Drive>> chain_drives_;
  std::vector<Drive> tree_drives_;
  std::unique_ptr<KDL::TreeFkSolverPos_recursive> tree_fk_;
};

}  // namespace hudor::test
