#include "generator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/Geometry>

namespace hudor::codegen {
namespace {

// ---------------------------------------------------------------------------------------------
// Constants of the model, folded at generation time.

// sin(pi), cos(pi/2) and the residues of constant products are ~1e-16, not 0: entries this close
// to 0 or +-1 are snapped so that they fold. The change is below 1e-15 (rad, or m per m of arm).
constexpr double k_snap = 1e-15;

double snap(double v) {
  if (std::abs(v) < k_snap) return 0.0;
  if (std::abs(v - 1.0) < k_snap) return 1.0;
  if (std::abs(v + 1.0) < k_snap) return -1.0;
  return v;
}

Eigen::Matrix3d snapped(Eigen::Matrix3d m) {
  for (int i = 0; i < 9; ++i) m.data()[i] = snap(m.data()[i]);
  return m;
}

Eigen::Vector3d snapped_translation(Eigen::Vector3d v) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(v[i]) < k_snap) v[i] = 0.0;
  return v;
}

Eigen::Isometry3d snapped(const Eigen::Isometry3d& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = snapped(Eigen::Matrix3d(t.linear()));
  out.translation() = snapped_translation(t.translation());
  return out;
}

// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy_matrix(const std::array<double, 3>& rpy) {
  const double sr = snap(std::sin(rpy[0])), cr = snap(std::cos(rpy[0]));
  const double sp = snap(std::sin(rpy[1])), cp = snap(std::cos(rpy[1]));
  const double sy = snap(std::sin(rpy[2])), cy = snap(std::cos(rpy[2]));
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  return snapped(Eigen::Matrix3d(rz * ry * rx));
}

Eigen::Isometry3d pose_matrix(const UrdfPose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rpy_matrix(p.rpy);
  t.translation() = Eigen::Vector3d(p.xyz[0], p.xyz[1], p.xyz[2]);
  return t;
}

// A rotation U with U e_z = axis, so that motion about (along) the axis becomes motion about (along)
// the z axis of a frame rotated by U: Rot_axis(q) = U Rz(q) U^T. Axis-aligned axes get a signed
// permutation, which folds away entirely.
Eigen::Matrix3d align_z_to(const Eigen::Vector3d& a) {
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(), ez = Eigen::Vector3d::UnitZ();
  Eigen::Matrix3d u;
  if (a == ez) return Eigen::Matrix3d::Identity();
  if (a == -ez) return Eigen::Vector3d(1, -1, -1).asDiagonal();
  if (a == ex) { u << ey, ez, ex; return u; }
  if (a == -ex) { u << ez, ey, -ex; return u; }
  if (a == ey) { u << ez, ex, ey; return u; }
  if (a == -ey) { u << ex, ez, -ey; return u; }
  int smallest = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(a[i]) < std::abs(a[smallest])) smallest = i;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  h[smallest] = 1.0;
  const Eigen::Vector3d x = (h - h.dot(a) * a).normalized();
  const Eigen::Vector3d y = a.cross(x);
  u << x, y, a;
  return u;
}

// For comments: a name on one line.
std::string one_line(std::string s) {
  for (char& ch : s)
    if (static_cast<unsigned char>(ch) < 0x20) ch = ' ';
  return s;
}

std::string num(double v) {
  if (v == 0.0) v = 0.0;  // no "-0"
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// A straight-line program over the scalar type S: every value is k * variable or a constant, and
// every statement is a sum of products of at most two variables. Folding and common
// subexpressions are handled here, so the emitted code holds only q-dependent arithmetic.

enum class VarKind { q, sin, cos, temp };
struct Var {
  VarKind kind;
  int index;  // q index, sin/cos slot, or statement index
};

struct Atom {
  double k = 0.0;
  int v = -1;  // -1: the constant k
  bool is_constant() const { return v < 0; }
};

struct Mono {
  double k;
  int a;  // variables, a <= b; b == -1 for a single variable
  int b;
};

struct Sum {
  double c = 0.0;
  std::vector<Mono> terms;
};

void add_mono(Sum& s, double k, int a, int b) {
  if (b >= 0 && b < a) std::swap(a, b);
  for (Mono& m : s.terms) {
    if (m.a == a && m.b == b) {
      m.k += k;
      return;
    }
  }
  s.terms.push_back({k, a, b});
}

void add(Sum& s, double k, Atom x) {
  if (k == 0.0 || x.k == 0.0) return;
  if (x.is_constant())
    s.c += k * x.k;
  else
    add_mono(s, k * x.k, x.v, -1);
}

void add(Sum& s, double k, Atom x, Atom y) {
  if (k == 0.0 || x.k == 0.0 || y.k == 0.0) return;
  const double kk = k * x.k * y.k;
  if (x.is_constant() && y.is_constant()) {
    s.c += kk;
  } else if (x.is_constant()) {
    add_mono(s, kk, y.v, -1);
  } else if (y.is_constant()) {
    add_mono(s, kk, x.v, -1);
  } else {
    add_mono(s, kk, x.v, y.v);
  }
}

struct Statement {
  int var;
  Sum expr;
  std::string comment;
};

struct Slot {  // one sin/cos pair: angle = multiplier * q(q_index) + offset
  int q_index;
  double multiplier;
  double offset;
};

class Program {
 public:
  int q_var(int i) { return cached(q_vars_, i, VarKind::q); }
  Atom sin_of(int slot) { return {1.0, cached(sin_vars_, slot, VarKind::sin)}; }
  Atom cos_of(int slot) { return {1.0, cached(cos_vars_, slot, VarKind::cos)}; }

  int add_slot(const Slot& s) {
    slots.push_back(s);
    return static_cast<int>(slots.size()) - 1;
  }

  /// Attached as a comment to the statements created from now on (the link being computed).
  std::string label;

  Atom materialize(Sum s) {
    const std::string& comment = label;
    std::erase_if(s.terms, [](const Mono& m) { return m.k == 0.0; });
    if (s.terms.empty()) return {s.c, -1};
    if (s.terms.size() == 1 && s.c == 0.0) {
      const Mono m = s.terms[0];
      if (m.b < 0) return {m.k, m.a};
      // k * a * b: the product a * b is the shared part.
      Sum unit;
      unit.terms.push_back({1.0, m.a, m.b});
      return {m.k, statement_for(unit, comment)};
    }
    return {1.0, statement_for(s, comment)};
  }

  std::vector<Var> vars;
  std::vector<Statement> statements;
  std::vector<Slot> slots;

 private:
  int cached(std::map<int, int>& cache, int i, VarKind kind) {
    auto it = cache.find(i);
    if (it != cache.end()) return it->second;
    vars.push_back({kind, i});
    const int id = static_cast<int>(vars.size()) - 1;
    cache.emplace(i, id);
    return id;
  }

  int statement_for(const Sum& s, const std::string& comment) {
    std::ostringstream key;
    key << num(s.c);
    for (const Mono& m : s.terms) key << '|' << num(m.k) << ',' << m.a << ',' << m.b;
    auto it = cse_.find(key.str());
    if (it != cse_.end()) return it->second;
    vars.push_back({VarKind::temp, static_cast<int>(statements.size())});
    const int id = static_cast<int>(vars.size()) - 1;
    statements.push_back({id, s, comment});
    cse_.emplace(key.str(), id);
    return id;
  }

  std::map<int, int> q_vars_, sin_vars_, cos_vars_;
  std::map<std::string, int> cse_;
};

using SymVec = std::array<Atom, 3>;
using SymRot = std::array<Atom, 9>;  // row-major

Atom constant(double k) { return {k, -1}; }

SymRot constant_rot(const Eigen::Matrix3d& m) {
  SymRot r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[3 * i + j] = constant(m(i, j));
  return r;
}

SymVec constant_vec(const Eigen::Vector3d& v) { return {constant(v[0]), constant(v[1]), constant(v[2])}; }

// R * K for a constant K.
SymRot times(Program& p, const SymRot& r, const Eigen::Matrix3d& k) {
  SymRot out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Sum s;
      for (int m = 0; m < 3; ++m) add(s, k(m, j), r[3 * i + m]);
      out[3 * i + j] = p.materialize(s);
    }
  return out;
}

// origin + R * v for a constant v.
SymVec transform_point(Program& p, const SymRot& r, const SymVec& origin, const Eigen::Vector3d& v) {
  SymVec out;
  for (int i = 0; i < 3; ++i) {
    Sum s;
    add(s, 1.0, origin[i]);
    for (int m = 0; m < 3; ++m) add(s, v[m], r[3 * i + m]);
    out[i] = p.materialize(s);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The kinematic model: the URDF's links below the root, the movable joints and their q indices.

struct ModelJoint {   // a movable joint of the model, independent or mimic
  int urdf_index;
  int child_link;     // model link index
  bool prismatic;
  int q_index;        // the independent joint that drives it (itself unless mimic)
  double multiplier;  // joint value = multiplier * q(q_index) + offset
  double offset;
  bool mimic;
};

struct Model {
  std::string root;
  std::vector<int> links;          // model link -> urdf link index, preorder from the root
  std::vector<int> link_parent;    // model link index, -1 for the root
  std::vector<int> link_joint;     // urdf joint index of the joint above the link, -1 for the root
  std::vector<ModelJoint> joints;  // movable joints, in URDF element order
  std::vector<int> q_joints;       // index into `joints` for each q index
  std::vector<int> tips;           // model link index of each tip
  std::map<std::string, int> link_index;
};

[[noreturn]] void fail(const UrdfModel& u, const std::string& what) { throw CodegenError(u.file + ": " + what); }

[[noreturn]] void fail_joint(const UrdfModel& u, const UrdfJoint& j, const std::string& what) {
  throw CodegenError(u.file + ":" + std::to_string(j.line) + ": <joint name=\"" + j.name + "\">: " + what);
}

Model build_model(const UrdfModel& u, const GenerateOptions& o) {
  Model m;
  std::map<std::string, int> urdf_link;
  for (std::size_t i = 0; i < u.links.size(); ++i) urdf_link.emplace(u.links[i], static_cast<int>(i));
  std::vector<int> parent_joint(u.links.size(), -1);
  std::vector<std::vector<int>> child_joints(u.links.size());
  for (std::size_t j = 0; j < u.joints.size(); ++j) {
    parent_joint[urdf_link.at(u.joints[j].child)] = static_cast<int>(j);
    child_joints[urdf_link.at(u.joints[j].parent)].push_back(static_cast<int>(j));
  }
  std::vector<std::string> roots;
  for (std::size_t i = 0; i < u.links.size(); ++i)
    if (parent_joint[i] < 0) roots.push_back(u.links[i]);
  if (roots.empty()) fail(u, "no root link: every link has a parent joint, so the joints form a cycle");
  if (roots.size() > 1) {
    std::string list;
    for (const std::string& r : roots) list += (list.empty() ? "'" : ", '") + r + "'";
    fail(u, "several root links (" + list + "): a URDF is one tree");
  }
  // With one root, a link the root does not reach lies on a cycle.
  {
    std::vector<bool> reached(u.links.size(), false);
    std::vector<int> stack{urdf_link.at(roots[0])};
    while (!stack.empty()) {
      const int l = stack.back();
      stack.pop_back();
      reached[l] = true;
      for (int j : child_joints[l]) stack.push_back(urdf_link.at(u.joints[j].child));
    }
    for (std::size_t i = 0; i < u.links.size(); ++i)
      if (!reached[i])
        fail_joint(u, u.joints[parent_joint[i]], "closes a cycle through link '" + u.links[i] + "'");
  }

  m.root = o.root.empty() ? roots[0] : o.root;
  if (urdf_link.count(m.root) == 0) fail(u, "root link '" + m.root + "' (--root) does not exist");

  // Preorder from the root; children in the order of their joints in the file.
  std::vector<std::pair<int, int>> stack{{urdf_link.at(m.root), -1}};
  while (!stack.empty()) {
    const auto [l, parent] = stack.back();
    stack.pop_back();
    const int index = static_cast<int>(m.links.size());
    m.links.push_back(l);
    m.link_parent.push_back(parent);
    m.link_joint.push_back(parent < 0 ? -1 : parent_joint[l]);
    m.link_index.emplace(u.links[l], index);
    const std::vector<int>& cj = child_joints[l];
    for (auto it = cj.rbegin(); it != cj.rend(); ++it) stack.push_back({urdf_link.at(u.joints[*it].child), index});
  }

  // Movable joints in element order; independent ones get q indices in that order.
  std::map<std::string, int> joint_by_name;
  for (std::size_t j = 0; j < u.joints.size(); ++j) joint_by_name.emplace(u.joints[j].name, static_cast<int>(j));
  std::map<int, int> q_of_urdf_joint;
  for (std::size_t j = 0; j < u.joints.size(); ++j) {
    const UrdfJoint& uj = u.joints[j];
    if (uj.type == UrdfJointType::fixed || m.link_index.count(uj.child) == 0 || m.root == uj.child) continue;
    ModelJoint mj{static_cast<int>(j), m.link_index.at(uj.child), uj.type == UrdfJointType::prismatic, -1, 1.0, 0.0,
                  uj.is_mimic};
    if (!uj.is_mimic) {
      mj.q_index = static_cast<int>(m.q_joints.size());
      q_of_urdf_joint.emplace(static_cast<int>(j), mj.q_index);
      m.q_joints.push_back(static_cast<int>(m.joints.size()));
    }
    m.joints.push_back(mj);
  }
  // Mimic joints follow their leader, through chains of mimics: q_m = k * q_leader + offset.
  for (ModelJoint& mj : m.joints) {
    if (!mj.mimic) continue;
    const UrdfJoint* j = &u.joints[mj.urdf_index];
    double k = 1.0, offset = 0.0;
    std::set<std::string> seen{j->name};
    while (j->is_mimic) {
      offset += k * j->mimic_offset;
      k *= j->mimic_multiplier;
      const UrdfJoint& leader = u.joints[joint_by_name.at(j->mimic_leader)];
      if (!seen.insert(leader.name).second)
        fail_joint(u, u.joints[mj.urdf_index], "<mimic> chain loops back to joint '" + leader.name + "'");
      if (leader.type == UrdfJointType::fixed)
        fail_joint(u, *j, "<mimic joint=\"" + leader.name + "\"> follows a fixed joint");
      j = &leader;
    }
    auto it = q_of_urdf_joint.find(joint_by_name.at(j->name));
    if (it == q_of_urdf_joint.end())
      fail_joint(u, u.joints[mj.urdf_index], "<mimic> leader '" + j->name + "' is not part of the model below '" + m.root + "'");
    mj.q_index = it->second;
    mj.multiplier = k;
    mj.offset = offset;
  }

  std::set<std::string> seen_tips;
  for (const std::string& tip : o.tips) {
    if (urdf_link.count(tip) == 0) fail(u, "--tips: unknown tip link '" + tip + "'");
    if (m.link_index.count(tip) == 0) fail(u, "--tips: tip link '" + tip + "' is not below the root link '" + m.root + "'");
    if (!seen_tips.insert(tip).second) fail(u, "--tips: tip link '" + tip + "' is listed twice");
    m.tips.push_back(m.link_index.at(tip));
  }
  if (m.tips.empty()) fail(u, "--tips: no tip link given");
  if (m.q_joints.empty()) fail(u, "the model below '" + m.root + "' has no movable joint");
  return m;
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics as a program.

struct Body {  // the frame after a movable joint, rotated so that the joint axis is its z axis
  SymRot r;
  SymVec p;
  SymVec axis;    // joint axis (the z column of the joint frame)
  SymVec origin;  // joint origin
};

struct LinkFrame {
  int body;                  // index into bodies, -1: the base frame itself
  Eigen::Isometry3d offset;  // constant transform from the body frame to the link frame
};

// Frames of the links of one subtree, relative to the subtree's base link: the root for the world
// frames, or a branch link (the palm) whose fingers are computed in its frame. A finger computed in
// the palm frame starts from constants, so it folds further, and it no longer waits for the arm:
// the two chains run side by side and meet in one transform at the end.
struct Frames {
  int base = 0;
  std::vector<Body> bodies;       // per model joint (valid below base)
  std::vector<LinkFrame> frames;  // per model link (valid in the subtree)
  std::vector<bool> in_subtree;   // per model link

  SymRot rotation(int body) const { return body < 0 ? constant_rot(Eigen::Matrix3d::Identity()) : bodies[body].r; }
  SymVec position(int body) const { return body < 0 ? constant_vec(Eigen::Vector3d::Zero()) : bodies[body].p; }
};

struct Kinematics {
  Program program;
  std::vector<int> joint_of_link;  // model joint index per model link, -1 if fixed or root
  // One sin/cos slot per distinct angle: a mimic joint with multiplier 1 and offset 0 shares its
  // leader's slot.
  std::map<std::tuple<int, double, double>, int> slot_of;
  Frames world;
  std::map<int, Frames> local;  // by branch link
};

Frames build_frames(Kinematics& k, const UrdfModel& u, const Model& m, int base) {
  Frames f;
  f.base = base;
  f.bodies.resize(m.joints.size());
  f.frames.resize(m.links.size());
  f.in_subtree.assign(m.links.size(), false);
  f.in_subtree[base] = true;
  f.frames[base] = {-1, Eigen::Isometry3d::Identity()};
  Program& p = k.program;
  for (std::size_t l = base + 1; l < m.links.size(); ++l) {
    if (!f.in_subtree[m.link_parent[l]]) continue;
    f.in_subtree[l] = true;
    const UrdfJoint& uj = u.joints[m.link_joint[l]];
    const LinkFrame& parent = f.frames[m.link_parent[l]];
    const Eigen::Isometry3d joint_origin = snapped(Eigen::Isometry3d(parent.offset * pose_matrix(uj.origin)));
    const int ji = k.joint_of_link[l];
    if (ji < 0) {
      f.frames[l] = {parent.body, joint_origin};
      continue;
    }
    const ModelJoint& mj = m.joints[ji];
    const Eigen::Matrix3d align = align_z_to(Eigen::Vector3d(uj.axis[0], uj.axis[1], uj.axis[2]));
    const Eigen::Matrix3d fixed_rotation = snapped(Eigen::Matrix3d(joint_origin.linear() * align));
    p.label = u.links[m.links[l]] + " (joint " + uj.name + (base > 0 ? ", in the frame of " + u.links[m.links[base]] : "") + ")";
    const SymRot parent_r = f.rotation(parent.body);
    const SymVec parent_p = f.position(parent.body);

    Body& b = f.bodies[ji];
    const SymRot a = times(p, parent_r, fixed_rotation);
    b.origin = transform_point(p, parent_r, parent_p, joint_origin.translation());
    b.axis = {a[2], a[5], a[8]};
    if (!mj.prismatic) {
      const auto key = std::make_tuple(mj.q_index, mj.multiplier, mj.offset);
      auto it = k.slot_of.find(key);
      const int slot = it != k.slot_of.end() ? it->second : p.add_slot({mj.q_index, mj.multiplier, mj.offset});
      k.slot_of.emplace(key, slot);
      const Atom c = p.cos_of(slot), s = p.sin_of(slot);
      for (int i = 0; i < 3; ++i) {
        Sum x, y;
        add(x, 1.0, a[3 * i], c);
        add(x, 1.0, a[3 * i + 1], s);
        add(y, 1.0, a[3 * i + 1], c);
        add(y, -1.0, a[3 * i], s);
        b.r[3 * i] = p.materialize(x);
        b.r[3 * i + 1] = p.materialize(y);
        b.r[3 * i + 2] = a[3 * i + 2];
      }
      b.p = b.origin;
    } else {
      Sum d;
      add_mono(d, mj.multiplier, p.q_var(mj.q_index), -1);
      d.c = mj.offset;
      const Atom displacement = p.materialize(d);
      b.r = a;
      for (int i = 0; i < 3; ++i) {
        Sum x;
        add(x, 1.0, b.origin[i]);
        add(x, 1.0, a[3 * i + 2], displacement);
        b.p[i] = p.materialize(x);
      }
    }
    Eigen::Isometry3d undo_align = Eigen::Isometry3d::Identity();
    undo_align.linear() = align.transpose();
    f.frames[l] = {ji, undo_align};
  }
  return f;
}

SymVec link_position(Program& p, const Frames& f, int link) {
  const LinkFrame& lf = f.frames[link];
  return transform_point(p, f.rotation(lf.body), f.position(lf.body), lf.offset.translation());
}

SymRot link_rotation(Program& p, const Frames& f, int link) {
  const LinkFrame& lf = f.frames[link];
  return times(p, f.rotation(lf.body), lf.offset.linear());
}

// R * v for symbolic R and v.
SymVec rotate(Program& p, const SymRot& r, const SymVec& v) {
  SymVec out;
  for (int i = 0; i < 3; ++i) {
    Sum s;
    for (int m = 0; m < 3; ++m) add(s, 1.0, r[3 * i + m], v[m]);
    out[i] = p.materialize(s);
  }
  return out;
}

SymVec plus(Program& p, const SymVec& a, const SymVec& b) {
  SymVec out;
  for (int i = 0; i < 3; ++i) {
    Sum s;
    add(s, 1.0, a[i]);
    add(s, 1.0, b[i]);
    out[i] = p.materialize(s);
  }
  return out;
}

SymRot product(Program& p, const SymRot& a, const SymRot& b) {
  SymRot out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Sum s;
      for (int m = 0; m < 3; ++m) add(s, 1.0, a[3 * i + m], b[3 * m + j]);
      out[3 * i + j] = p.materialize(s);
    }
  return out;
}

// Branch links: not the root, and with two or more child subtrees that hold tips.
std::vector<bool> branch_links(const Model& m) {
  const int n = static_cast<int>(m.links.size());
  std::vector<int> tips_below(n, 0);
  for (int t : m.tips) ++tips_below[t];
  for (int l = n - 1; l > 0; --l) tips_below[m.link_parent[l]] += tips_below[l];
  std::vector<int> tip_children(n, 0);
  for (int l = 1; l < n; ++l)
    if (tips_below[l] > 0) ++tip_children[m.link_parent[l]];
  std::vector<bool> branch(n, false);
  for (int l = 1; l < n; ++l) branch[l] = tip_children[l] >= 2;
  return branch;
}

// The deepest branch link strictly above `link`, or 0 (the root) if there is none.
int branch_above(const Model& m, const std::vector<bool>& branch, int link) {
  for (int l = m.link_parent[link]; l > 0; l = m.link_parent[l])
    if (branch[l]) return l;
  return 0;
}

Kinematics build_kinematics(const UrdfModel& u, const Model& m) {
  Kinematics k;
  k.joint_of_link.assign(m.links.size(), -1);
  for (std::size_t j = 0; j < m.joints.size(); ++j) k.joint_of_link[m.joints[j].child_link] = static_cast<int>(j);
  k.world = build_frames(k, u, m, 0);
  const std::vector<bool> branch = branch_links(m);
  for (int t : m.tips) {
    const int b = branch_above(m, branch, t);
    if (b > 0 && k.local.count(b) == 0) k.local.emplace(b, build_frames(k, u, m, b));
  }
  return k;
}

// Model joints between a base link and a link, base first.
std::vector<int> chain_of(const Model& m, const Kinematics& k, int link, int base = 0) {
  std::vector<int> chain;
  for (int l = link; l != base && l > 0; l = m.link_parent[l])
    if (k.joint_of_link[l] >= 0) chain.push_back(k.joint_of_link[l]);
  std::reverse(chain.begin(), chain.end());
  return chain;
}

// Position, orientation and Jacobian of a tip, through its branch link's frame where it has one.
struct TipKinematics {
  SymVec p;
  SymRot r;
  std::vector<SymVec> linear;   // per q index
  std::vector<SymVec> angular;  // per q index
  std::vector<bool> nonzero;    // per q index: the joint moves the tip
};

TipKinematics tip_kinematics(Kinematics& k, const Model& m, const std::vector<bool>& branch, int link,
                             const std::string& name) {
  Program& p = k.program;
  const int base = branch_above(m, branch, link);
  const Frames& f = base > 0 ? k.local.at(base) : k.world;
  TipKinematics out;

  // Position and orientation: the tip in the base frame, then the base's world pose.
  p.label = "tip " + name;
  const SymVec p_local = link_position(p, f, link);
  SymRot base_r = constant_rot(Eigen::Matrix3d::Identity());
  if (base > 0) {
    base_r = link_rotation(p, k.world, base);
    out.p = plus(p, link_position(p, k.world, base), rotate(p, base_r, p_local));
  } else {
    out.p = p_local;
  }

  // Jacobian columns: joints above the base in the world frame, joints below it in the base frame
  // rotated into the world.
  p.label = "Jacobian of tip " + name;
  const int dof = static_cast<int>(m.q_joints.size());
  std::vector<Sum> lin(dof * 3), ang(dof * 3);
  out.nonzero.assign(dof, false);
  auto add_column = [&](const ModelJoint& mj, const Body& b, const SymVec& tip, const SymRot* to_world) {
    const int col = mj.q_index;
    out.nonzero[col] = true;
    SymVec v = b.axis, w = b.axis;
    if (!mj.prismatic) {
      SymVec d;
      for (int i = 0; i < 3; ++i) {
        Sum s;
        add(s, 1.0, tip[i]);
        add(s, -1.0, b.origin[i]);
        d[i] = p.materialize(s);
      }
      for (int i = 0; i < 3; ++i) {
        const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
        Sum s;
        add(s, 1.0, b.axis[i1], d[i2]);
        add(s, -1.0, b.axis[i2], d[i1]);
        v[i] = p.materialize(s);
      }
    }
    if (to_world != nullptr) {
      v = rotate(p, *to_world, v);
      if (!mj.prismatic) w = rotate(p, *to_world, w);
    }
    for (int i = 0; i < 3; ++i) {
      add(lin[3 * col + i], mj.multiplier, v[i]);
      if (!mj.prismatic) add(ang[3 * col + i], mj.multiplier, w[i]);
    }
  };
  for (int ji : chain_of(m, k, base)) add_column(m.joints[ji], k.world.bodies[ji], out.p, nullptr);
  for (int ji : chain_of(m, k, link, base)) add_column(m.joints[ji], f.bodies[ji], p_local, base > 0 ? &base_r : nullptr);
  out.linear.resize(dof);
  out.angular.resize(dof);
  for (int c = 0; c < dof; ++c)
    for (int i = 0; i < 3; ++i) {
      out.linear[c][i] = p.materialize(lin[3 * c + i]);
      out.angular[c][i] = p.materialize(ang[3 * c + i]);
    }

  p.label = "orientation of tip " + name;
  out.r = base > 0 ? product(p, base_r, link_rotation(p, f, link)) : link_rotation(p, f, link);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Emission of the program: once, for every function of the header.
//
// The header's functions all run one private function template, `program<Tip, Value, Jacobian>`:
// the sin and cos of the joint angles the requested Tip needs (one vectorised call over a tip's
// chain, or every joint), every statement any function needs (in program order), and one
// `if constexpr` block of outputs per kind (Tip, value or Jacobian). Each statement sits under an
// `if constexpr` naming the blocks that need it, so an instantiation compiles exactly the
// arithmetic of its own outputs, as one function body per output did before.

struct Output {
  std::string lhs;
  Atom value;
};

struct OutputBlock {
  std::string tip;  // the Tip of the blocks: k_link_poses, k_all_tips or a tip index
  bool jacobian;    // false: the value (Value), true: the Jacobian (Jacobian)
  std::vector<Output> outputs;
};

class Emitter {
 public:
  explicit Emitter(const Program& p) : p_(p) {}

  std::string program(const std::vector<OutputBlock>& blocks, const std::string& indent) const {
    const std::size_t nvars = p_.vars.size();
    // Liveness per Tip (the value and Jacobian blocks of one Tip share their sin/cos).
    std::vector<std::string> tips;
    std::map<std::string, std::vector<bool>> live_of;
    for (const OutputBlock& b : blocks) {
      if (live_of.count(b.tip) == 0) tips.push_back(b.tip);
      std::vector<bool>& live = live_of[b.tip];
      live.resize(nvars, false);
      mark_live(b.outputs, live);
    }
    std::vector<bool> live(nvars, false);
    for (const auto& [tip, l] : live_of)
      for (std::size_t v = 0; v < nvars; ++v) live[v] = live[v] || l[v];

    // sin/cos slots: numbered over all live slots, in slot order; one selection per Tip.
    auto slots_of = [&](const std::vector<bool>& l) {
      std::vector<bool> used(p_.slots.size(), false);
      for (std::size_t v = 0; v < nvars; ++v)
        if (l[v] && (p_.vars[v].kind == VarKind::sin || p_.vars[v].kind == VarKind::cos)) used[p_.vars[v].index] = true;
      return used;
    };
    const std::vector<bool> all_slots = slots_of(live);
    std::vector<int> slot_local(p_.slots.size(), -1);
    int nslots = 0;
    for (std::size_t s = 0; s < p_.slots.size(); ++s)
      if (all_slots[s]) slot_local[s] = nslots++;
    bool q_used = false;
    for (std::size_t v = 0; v < nvars; ++v) q_used = q_used || (live[v] && p_.vars[v].kind == VarKind::q);

    std::vector<int> temp_local(p_.statements.size(), -1);
    auto name = [&](int v) -> std::string {
      const Var& var = p_.vars[v];
      switch (var.kind) {
        case VarKind::q: return "q(" + std::to_string(var.index) + ")";
        case VarKind::sin: return "s[" + std::to_string(slot_local[var.index]) + "]";
        case VarKind::cos: return "c[" + std::to_string(slot_local[var.index]) + "]";
        case VarKind::temp: return "t" + std::to_string(temp_local[var.index]);
      }
      return {};
    };

    std::ostringstream out;
    out << indent << "using S = typename DerivedQ::Scalar;\n";
    if (nslots > 0) {
      // Tips with the same selection share one lane table, in the order of their first block.
      std::vector<std::pair<std::vector<bool>, std::vector<std::string>>> selections;
      for (const std::string& tip : tips) {
        const std::vector<bool> used = slots_of(live_of.at(tip));
        auto it = std::find_if(selections.begin(), selections.end(), [&](const auto& sel) { return sel.first == used; });
        if (it == selections.end())
          selections.push_back({used, {tip}});
        else
          it->second.push_back(tip);
      }
      // Lists of eight to a line.
      auto wrapped = [&](const std::vector<std::string>& items, const std::string& in, std::size_t per_line) {
        std::string text;
        for (std::size_t a = 0; a < items.size(); ++a)
          text += (a == 0 ? "" : a % per_line == 0 ? ",\n" + in : ", ") + items[a];
        return text;
      };
      std::vector<std::string> angles;
      for (std::size_t sl = 0; sl < p_.slots.size(); ++sl) {
        if (!all_slots[sl]) continue;
        const Slot& slot = p_.slots[sl];
        if (slot.multiplier == 1.0 && slot.offset == 0.0)
          angles.push_back("S(q(" + std::to_string(slot.q_index) + "))");
        else
          angles.push_back("S(S(" + num(slot.multiplier) + ") * q(" + std::to_string(slot.q_index) + ") + S(" + num(slot.offset) + "))");
      }
      const std::string n = std::to_string(nslots);
      const std::string angle_list = "{{" + wrapped(angles, indent + "    ", 8) + "}}";
      if (selections.size() == 1) {
        out << indent << "// sin and cos of the joint angles, in one vectorised call.\n"
            << indent << "const std::array<S, " << n << "> angle" << angle_list << ";\n"
            << indent << "std::array<S, " << n << "> s, c;\n"
            << indent << "hudor::sincos(angle, s, c);\n";
      } else {
        out << indent << "// sin and cos of the joint angles this Tip's outputs need, in one vectorised call: lane[k] is\n"
            << indent << "// angle k's place among them, -1 for an angle they do not need (s[k], c[k] read by k).\n"
            << indent << "const std::array<S, " << n << "> angle" << angle_list << ";\n"
            << indent << "constexpr std::array<int, " << n << "> lane =\n";
        for (std::size_t k = 0; k < selections.size(); ++k) {
          const auto& [used, sel_tips] = selections[k];
          std::vector<std::string> lanes;
          int next = 0;
          for (std::size_t sl = 0; sl < p_.slots.size(); ++sl)
            if (all_slots[sl]) lanes.push_back(used[sl] ? std::to_string(next++) : "-1");
          std::string cond, names;
          for (const std::string& t : sel_tips) {
            cond += (cond.empty() ? "" : " || ") + std::string("Tip == ") + t;
            names += (names.empty() ? "" : ", ") + t;
          }
          const std::string table = "std::array<int, " + n + ">{{" + wrapped(lanes, indent + "          ", 16) + "}}";
          if (k + 1 < selections.size())
            out << indent << "    " << (k == 0 ? "  " : ": ") << "(" << cond << ") ? " << table << "\n";
          else
            out << indent << "    : " << table << ";  // Tip == " << names << "\n";
        }
        out << indent << "const auto [s, c] = hudor::sincos_selected<lane>(angle);\n";
      }
    } else if (!q_used) {
      out << indent << "static_cast<void>(q);\n";
    }

    // Each statement is compiled only by the instantiations whose outputs need it: one needed by
    // every output block is a plain `const S`; the others are declared, then assigned under an
    // `if constexpr` naming the blocks that need them (consecutive statements with the same blocks
    // share one). A statement's dependencies are needed wherever it is, so they are always set.
    std::vector<std::vector<bool>> live_block(blocks.size(), std::vector<bool>(nvars, false));
    for (std::size_t b = 0; b < blocks.size(); ++b) mark_live(blocks[b].outputs, live_block[b]);
    auto guard_of = [&](int v) {
      std::string guard;
      int terms = 0;
      bool everywhere = true;
      for (const std::string& tip : tips) {
        std::vector<std::size_t> own, needing;
        for (std::size_t b = 0; b < blocks.size(); ++b)
          if (blocks[b].tip == tip) {
            own.push_back(b);
            if (live_block[b][v]) needing.push_back(b);
          }
        everywhere = everywhere && needing.size() == own.size();
        if (needing.empty()) continue;
        std::string term = "Tip == " + tip;
        if (needing.size() < own.size()) {
          std::string kinds;
          for (std::size_t b : needing) kinds += (kinds.empty() ? "" : " || ") + std::string(blocks[b].jacobian ? "Jacobian" : "Value");
          term = "(" + term + " && " + (needing.size() > 1 ? "(" + kinds + ")" : kinds) + ")";
        }
        guard += (guard.empty() ? "" : " || ") + term;
        ++terms;
      }
      if (terms == 1 && guard.front() == '(') guard = guard.substr(1, guard.size() - 2);
      return everywhere ? std::string() : guard;
    };
    // Program order (each instantiation then sees its statements in the order of the old per-output
    // bodies); consecutive statements with the same guard form one run.
    const std::size_t nst = p_.statements.size();
    std::vector<std::string> guard(nst);
    std::vector<std::vector<std::size_t>> runs;
    for (std::size_t i = 0; i < nst; ++i) {
      if (!live[p_.statements[i].var]) continue;
      guard[i] = guard_of(p_.statements[i].var);
      if (runs.empty() || guard[runs.back().front()] != guard[i]) runs.emplace_back();
      runs.back().push_back(i);
    }

    int ntemps = 0;
    std::string last_comment;
    for (const std::vector<std::size_t>& run : runs) {
      const std::string& g = guard[run.front()];
      std::string in = indent;
      if (!g.empty()) {
        out << indent << "S";
        for (std::size_t r = 0; r < run.size(); ++r) {
          temp_local[run[r]] = ntemps + static_cast<int>(r);
          out << (r == 0 ? " " : r % 12 == 0 ? ",\n" + indent + "  " : ", ") << "t" << temp_local[run[r]];
        }
        out << ";\n" << indent << "if constexpr (" << g << ") {\n";
        in += "  ";
        last_comment.clear();
      }
      for (std::size_t r : run) {
        const Statement& st = p_.statements[r];
        temp_local[r] = ntemps++;
        if (!st.comment.empty() && st.comment != last_comment) {
          out << in << "// " << one_line(st.comment) << "\n";
          last_comment = st.comment;
        }
        out << in << (g.empty() ? "const S " : "") << "t" << temp_local[r] << " = " << render(st.expr, name) << ";\n";
      }
      if (!g.empty()) {
        out << indent << "}\n";
        last_comment.clear();
      }
    }
    for (const OutputBlock& b : blocks) {
      out << indent << "if constexpr (Tip == " << b.tip << " && " << (b.jacobian ? "Jacobian" : "Value") << ") {\n";
      for (const Output& o : b.outputs) {
        Sum s;
        add(s, 1.0, o.value);
        out << indent << "  " << o.lhs << " = " << render(s, name) << ";\n";
      }
      out << indent << "}\n";
    }
    return out.str();
  }

 private:
  void mark_live(const std::vector<Output>& outputs, std::vector<bool>& live) const {
    std::vector<int> todo;
    for (const Output& o : outputs)
      if (!o.value.is_constant()) todo.push_back(o.value.v);
    while (!todo.empty()) {
      const int v = todo.back();
      todo.pop_back();
      if (live[v]) continue;
      live[v] = true;
      if (p_.vars[v].kind != VarKind::temp) continue;
      for (const Mono& m : p_.statements[p_.vars[v].index].expr.terms) {
        todo.push_back(m.a);
        if (m.b >= 0) todo.push_back(m.b);
      }
    }
  }

  static std::string render(const Sum& s, const std::function<std::string(int)>& name) {
    std::string out;
    bool first = true;
    for (const Mono& m : s.terms) {
      if (m.k == 0.0) continue;
      std::string factors = name(m.a);
      if (m.b >= 0) factors += " * " + name(m.b);
      const double mag = std::abs(m.k);
      std::string term = mag == 1.0 ? factors : "S(" + num(mag) + ") * " + factors;
      if (first)
        out += (m.k < 0 ? "-" : "") + term;
      else
        out += (m.k < 0 ? " - " : " + ") + term;
      first = false;
    }
    if (s.c != 0.0 || first) {
      if (first)
        out += "S(" + num(s.c) + ")";
      else
        out += (s.c < 0 ? " - S(" : " + S(") + num(std::abs(s.c)) + ")";
    }
    return out;
  }

  const Program& p_;
};

// ---------------------------------------------------------------------------------------------
// The header text.

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

template <class T, class F>
std::string list(const std::vector<T>& v, F f, const std::string& indent, int per_line) {
  std::ostringstream out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i % per_line == 0) out << "\n" << indent;
    out << f(v[i]) << (i + 1 < v.size() ? "," : "");
    if (i + 1 < v.size() && (i + 1) % per_line != 0) out << " ";
  }
  return out.str();
}

std::string limit(double v) {
  if (std::isinf(v)) return v > 0 ? "k_inf" : "-k_inf";
  return num(v);
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; });
}

// For string literals: quotes, backslashes and control characters escaped.
std::string escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (static_cast<unsigned char>(ch) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", static_cast<unsigned char>(ch));
      out += buf;
      continue;
    }
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out;
}


}  // namespace

std::string generate_header(const UrdfModel& u, const GenerateOptions& o) {
  if (!is_identifier(o.class_name)) throw CodegenError("--name: '" + o.class_name + "' is not a C++ identifier");
  if (o.name_space.empty()) throw CodegenError("--namespace: empty (omit it for hudor::robots)");
  {
    std::string ns = o.name_space;
    std::size_t pos = 0;
    while (!ns.empty()) {
      pos = ns.find("::");
      const std::string part = ns.substr(0, pos);
      if (!is_identifier(part)) throw CodegenError("--namespace: '" + o.name_space + "' is not a C++ namespace name");
      if (pos == std::string::npos) break;
      ns = ns.substr(pos + 2);
    }
  }
  if (o.collision && !u.unsupported_collisions.empty())
    throw CodegenError(u.unsupported_collisions.front() +
                       ": only box, cylinder and sphere collision geometry is supported (--no-collision omits collision shapes)");

  const Model m = build_model(u, o);
  Kinematics k = build_kinematics(u, m);
  const int dof = static_cast<int>(m.q_joints.size());
  const int ntips = static_cast<int>(m.tips.size());
  const int nlinks = static_cast<int>(m.links.size());

  // All outputs, built once so that common subexpressions are shared.
  auto link_name = [&](int l) { return u.links[m.links[l]]; };
  // The all-tips functions go through the branch links' frames (shorter dependency chains, fewer
  // operations); the one-tip functions through the world frames, which are cheaper for a single chain.
  const std::vector<bool> branch = branch_links(m), no_branch(m.links.size(), false);
  std::vector<TipKinematics> tip_j, tip_world;
  for (int t = 0; t < ntips; ++t) tip_j.push_back(tip_kinematics(k, m, branch, m.tips[t], link_name(m.tips[t])));
  for (int t = 0; t < ntips; ++t) tip_world.push_back(tip_kinematics(k, m, no_branch, m.tips[t], link_name(m.tips[t])));
  std::vector<SymVec> tip_p(ntips), tip_world_p(ntips);
  std::vector<SymRot> tip_world_r(ntips);
  for (int t = 0; t < ntips; ++t) {
    tip_p[t] = tip_j[t].p;
    tip_world_p[t] = tip_world[t].p;
    tip_world_r[t] = tip_world[t].r;
  }
  std::vector<SymVec> link_p(nlinks);
  std::vector<SymRot> link_r(nlinks);
  for (int l = 0; l < nlinks; ++l) {
    k.program.label = "link " + link_name(l);
    link_p[l] = link_position(k.program, k.world, l);
    link_r[l] = link_rotation(k.program, k.world, l);
  }

  // The output blocks of the program, one per Tip and kind; the functions select them.
  const std::string ix = ", ";
  std::vector<OutputBlock> blocks;
  {
    OutputBlock links{"k_link_poses", false, {}};
    for (int l = 0; l < nlinks; ++l) {
      const std::string p = "value[" + std::to_string(l) + "]";
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          links.outputs.push_back({p + ".linear()(" + std::to_string(i) + ix + std::to_string(j) + ")", link_r[l][3 * i + j]});
      for (int i = 0; i < 3; ++i) links.outputs.push_back({p + ".translation()(" + std::to_string(i) + ")", link_p[l][i]});
    }
    blocks.push_back(links);
  }
  {
    OutputBlock positions{"k_all_tips", false, {}}, jacobian{"k_all_tips", true, {}};
    for (int t = 0; t < ntips; ++t)
      for (int i = 0; i < 3; ++i)
        positions.outputs.push_back({"value(" + std::to_string(i) + ix + std::to_string(t) + ")", tip_p[t][i]});
    for (int c = 0; c < dof; ++c)
      for (int t = 0; t < ntips; ++t)
        for (int i = 0; i < 3; ++i)
          jacobian.outputs.push_back({"jacobian(" + std::to_string(3 * t + i) + ix + std::to_string(c) + ")", tip_j[t].linear[c][i]});
    blocks.push_back(positions);
    blocks.push_back(jacobian);
  }
  for (int t = 0; t < ntips; ++t) {
    OutputBlock pose{std::to_string(t), false, {}}, frame{std::to_string(t), true, {}};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        pose.outputs.push_back({"value.linear()(" + std::to_string(i) + ix + std::to_string(j) + ")", tip_world_r[t][3 * i + j]});
    for (int i = 0; i < 3; ++i) pose.outputs.push_back({"value.translation()(" + std::to_string(i) + ")", tip_world_p[t][i]});
    for (int c = 0; c < dof; ++c) {
      for (int i = 0; i < 3; ++i)
        frame.outputs.push_back({"jacobian(" + std::to_string(i) + ix + std::to_string(c) + ")", tip_world[t].linear[c][i]});
      for (int i = 0; i < 3; ++i)
        frame.outputs.push_back({"jacobian(" + std::to_string(3 + i) + ix + std::to_string(c) + ")", tip_world[t].angular[c][i]});
    }
    blocks.push_back(pose);
    blocks.push_back(frame);
  }

  const Emitter e(k.program);
  const std::string in2 = "    ";
  const std::string file_name = std::filesystem::path(u.file).filename().string();

  // Names and metadata.
  std::vector<std::string> joint_names, link_names, tip_names;
  for (int qi = 0; qi < dof; ++qi) joint_names.push_back(u.joints[m.joints[m.q_joints[qi]].urdf_index].name);
  for (int l : m.links) link_names.push_back(u.links[l]);
  for (int t : m.tips) tip_names.push_back(u.links[m.links[t]]);

  std::ostringstream h;
  h << "#pragma once\n"
    << k_generated_line << one_line(file_name) << " (robot \"" << escape(u.robot_name) << "\"). Do not edit:\n"
    << "// regenerate with hudor-codegen --urdf " << one_line(file_name) << " --tips ";
  for (int t = 0; t < ntips; ++t) h << (t ? "," : "") << one_line(tip_names[t]);
  h << " --name " << o.class_name << " --namespace " << o.name_space;
  if (!o.root.empty()) h << " --root " << one_line(o.root);
  if (!o.collision) h << " --no-collision";
  h << "\n//\n"
    << "// Root frame: link \"" << one_line(m.root) << "\". Lengths in m, angles in rad.\n"
    << "// q order (the order of the independent <joint> elements in the URDF file):\n";
  for (int qi = 0; qi < dof; ++qi) {
    const UrdfJoint& uj = u.joints[m.joints[m.q_joints[qi]].urdf_index];
    const char* type = uj.type == UrdfJointType::revolute ? "revolute" : uj.type == UrdfJointType::continuous ? "continuous" : "prismatic";
    h << "//   q(" << qi << ") " << one_line(uj.name) << " (" << type << ")\n";
  }
  int nmimic = 0;
  for (const ModelJoint& mj : m.joints)
    if (mj.mimic) {
      if (nmimic++ == 0) h << "// Mimic joints (not in q; value = multiplier * q(leader) + offset):\n";
      h << "//   " << one_line(u.joints[mj.urdf_index].name) << " = " << num(mj.multiplier) << " * q(" << mj.q_index << ") + "
        << num(mj.offset) << "\n";
    }
  h << "// Tips:";
  for (int t = 0; t < ntips; ++t) h << " " << t << " " << one_line(tip_names[t]) << (t + 1 < ntips ? "," : "\n");
  h << "\n"
    << "#include <array>\n#include <limits>\n#include <string_view>\n\n"
    << "#include <Eigen/Core>\n#include <Eigen/Geometry>\n\n"
    << "#include <hudor/kinematics/collision_shape.hpp>\n"
    << "#include <hudor/kinematics/robot_model.hpp>\n"
    << "#include <hudor/kinematics/sincos.hpp>\n\n";
  h << "namespace " << o.name_space << " {\n\n";
  h << "/// Kinematics of \"" << escape(u.robot_name) << "\" (" << file_name << "), root \"" << m.root << "\", " << dof
    << " joints, " << ntips << " tips: a stateless RobotModel.\n";
  h << "struct " << o.class_name << " {\n";
  h << "  static constexpr int dof = " << dof << ";\n"
    << "  static constexpr int num_tips = " << ntips << ";\n"
    << "  static constexpr int num_links = " << nlinks << ";\n"
    << "  static constexpr int num_mimic_joints = " << nmimic << ";\n"
    << "  static constexpr std::string_view robot_name = \"" << escape(u.robot_name) << "\";\n"
    << "  static constexpr std::string_view urdf_file = \"" << escape(file_name) << "\";\n"
    << "  static constexpr std::string_view root_link = \"" << escape(m.root) << "\";\n\n";
  auto q_str = [](const std::string& s) { return quoted(escape(s)); };
  h << "  /// Independent joints, in q order.\n"
    << "  static constexpr std::array<std::string_view, dof> joint_names{{" << list(joint_names, q_str, in2, 3) << "}};\n";
  std::vector<std::string> types, lower, upper, velocity, effort, parents, joint_links;
  for (int qi = 0; qi < dof; ++qi) {
    const ModelJoint& mj = m.joints[m.q_joints[qi]];
    const UrdfJoint& uj = u.joints[mj.urdf_index];
    types.push_back(uj.type == UrdfJointType::revolute ? "hudor::JointType::revolute"
                    : uj.type == UrdfJointType::continuous ? "hudor::JointType::continuous"
                                                            : "hudor::JointType::prismatic");
    lower.push_back(limit(uj.type == UrdfJointType::continuous ? -INFINITY : uj.lower));
    upper.push_back(limit(uj.type == UrdfJointType::continuous ? INFINITY : uj.upper));
    velocity.push_back(limit(uj.velocity));
    effort.push_back(limit(uj.effort));
    int parent = -1;
    for (int l = m.link_parent[mj.child_link]; l > 0 && parent < 0; l = m.link_parent[l]) {
      const int ji = k.joint_of_link[l];
      if (ji >= 0 && !m.joints[ji].mimic) parent = m.joints[ji].q_index;
    }
    parents.push_back(std::to_string(parent));
    joint_links.push_back(std::to_string(mj.child_link));
  }
  auto id = [](const std::string& s) { return s; };
  h << "  static constexpr std::array<hudor::JointType, dof> joint_types{{" << list(types, id, in2, 3) << "}};\n";
  h << "  static constexpr double k_inf = std::numeric_limits<double>::infinity();\n"
    << "  /// Position limits (rad or m), +-infinity for continuous joints.\n"
    << "  static constexpr std::array<double, dof> lower_limits{{" << list(lower, id, in2, 4) << "}};\n"
    << "  static constexpr std::array<double, dof> upper_limits{{" << list(upper, id, in2, 4) << "}};\n"
    << "  /// Velocity limits (rad/s or m/s) and effort limits (N m or N); infinity where the URDF gives none.\n"
    << "  static constexpr std::array<double, dof> velocity_limits{{" << list(velocity, id, in2, 4) << "}};\n"
    << "  static constexpr std::array<double, dof> effort_limits{{" << list(effort, id, in2, 4) << "}};\n"
    << "  /// Nearest upstream joint in q (-1: none).\n"
    << "  static constexpr std::array<int, dof> joint_parents{{" << list(parents, id, in2, 11) << "}};\n"
    << "  /// The link each joint moves (its child link), an index into link_names.\n"
    << "  static constexpr std::array<int, dof> joint_links{{" << list(joint_links, id, in2, 11) << "}};\n\n";

  std::vector<std::string> mimic_names, mimic_leaders, mimic_mult, mimic_off;
  for (const ModelJoint& mj : m.joints)
    if (mj.mimic) {
      mimic_names.push_back(u.joints[mj.urdf_index].name);
      mimic_leaders.push_back(std::to_string(mj.q_index));
      mimic_mult.push_back(num(mj.multiplier));
      mimic_off.push_back(num(mj.offset));
    }
  h << "  /// Mimic joints: value = mimic_multipliers[i] * q(mimic_leaders[i]) + mimic_offsets[i].\n"
    << "  static constexpr std::array<std::string_view, num_mimic_joints> mimic_joint_names{{"
    << list(mimic_names, q_str, in2, 3) << "}};\n"
    << "  static constexpr std::array<int, num_mimic_joints> mimic_leaders{{" << list(mimic_leaders, id, in2, 11) << "}};\n"
    << "  static constexpr std::array<double, num_mimic_joints> mimic_multipliers{{" << list(mimic_mult, id, in2, 4)
    << "}};\n"
    << "  static constexpr std::array<double, num_mimic_joints> mimic_offsets{{" << list(mimic_off, id, in2, 4) << "}};\n\n";

  std::vector<std::string> link_parents;
  for (int l = 0; l < nlinks; ++l) link_parents.push_back(std::to_string(m.link_parent[l]));
  std::vector<std::string> tip_links;
  for (int t : m.tips) tip_links.push_back(std::to_string(t));
  h << "  /// Links below the root, parents before children (link 0 is the root).\n"
    << "  static constexpr std::array<std::string_view, num_links> link_names{{" << list(link_names, q_str, in2, 3) << "}};\n"
    << "  static constexpr std::array<int, num_links> link_parents{{" << list(link_parents, id, in2, 11) << "}};\n"
    << "  static constexpr std::array<std::string_view, num_tips> tip_names{{" << list(tip_names, q_str, in2, 4) << "}};\n"
    << "  static constexpr std::array<int, num_tips> tip_links{{" << list(tip_links, id, in2, 11) << "}};\n";
  std::vector<std::string> chains;
  for (int t = 0; t < ntips; ++t) {
    std::string row = "{{";
    for (int c = 0; c < dof; ++c) row += std::string(c ? ", " : "") + (tip_j[t].nonzero[c] ? "true" : "false");
    chains.push_back(row + "}}");
  }
  h << "  /// tip_chains[i][j]: joint j moves tip i (its Jacobian column is not identically zero).\n"
    << "  static constexpr std::array<std::array<bool, dof>, num_tips> tip_chains{{" << list(chains, id, in2, 1) << "}};\n\n";

  // Collision shapes.
  std::vector<std::string> shapes;
  if (o.collision) {
    for (const UrdfCollision& c : u.collisions) {
      auto it = m.link_index.find(c.link);
      if (it == m.link_index.end()) continue;  // above the chosen root
      const Eigen::Isometry3d t = snapped(pose_matrix(c.origin));
      std::ostringstream s;
      s << "{hudor::ShapeType::" << (c.shape == UrdfShape::box ? "box" : c.shape == UrdfShape::cylinder ? "cylinder" : "sphere")
        << ", " << it->second << ", {{" << num(c.size[0]) << ", " << num(c.size[1]) << ", " << num(c.size[2]) << "}}, {{"
        << num(t.translation()[0]) << ", " << num(t.translation()[1]) << ", " << num(t.translation()[2]) << "}}, {{";
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) s << num(t.linear()(i, j)) << (i == 2 && j == 2 ? "" : ", ");
      s << "}}}";
      shapes.push_back(s.str());
    }
  }
  h << "  /// Collision primitives from the URDF's <collision> elements (" << (o.collision ? "box, cylinder, sphere" : "omitted: --no-collision")
    << ").\n"
    << "  static constexpr std::array<hudor::CollisionShape, " << shapes.size() << "> collision_shapes{{"
    << list(shapes, id, in2, 1) << "}};\n\n";

  // Kinematics: the public functions select blocks of the one program below them.
  const std::string check_q =
      "    static_assert(DerivedQ::SizeAtCompileTime == dof || DerivedQ::SizeAtCompileTime == Eigen::Dynamic,\n"
      "                  \"q must have dof entries\");\n"
      "    eigen_assert(q.size() == dof);\n";
  const std::string check_tip = "    eigen_assert(tip >= 0 && tip < num_tips);\n";
  const std::string pose_type = "Eigen::Transform<typename DerivedQ::Scalar, 3, Eigen::Isometry>";
  h << "  /// Tip positions (m, root frame): column i is tip i.\n"
    << "  template <class DerivedQ, class DerivedP>\n"
    << "  static void tip_positions(const Eigen::MatrixBase<DerivedQ>& q, Eigen::MatrixBase<DerivedP>& positions) {\n"
    << check_q << "    positions.derived().resize(3, num_tips);\n"
    << "    program<k_all_tips, true, false>(q, positions, positions);\n  }\n\n";
  h << "  template <class DerivedQ>\n"
    << "  static Eigen::Matrix<typename DerivedQ::Scalar, 3, num_tips> tip_positions(const Eigen::MatrixBase<DerivedQ>& q) {\n"
    << "    Eigen::Matrix<typename DerivedQ::Scalar, 3, num_tips> positions;\n"
    << "    tip_positions(q, positions);\n    return positions;\n  }\n\n";
  h << "  /// Stacked position Jacobian d tip_positions / dq: tip i in rows 3i..3i+2 (columns of joints that do\n"
    << "  /// not move a tip are zero and not computed).\n"
    << "  template <class DerivedQ, class DerivedJ>\n"
    << "  static void tip_jacobian(const Eigen::MatrixBase<DerivedQ>& q, Eigen::MatrixBase<DerivedJ>& jacobian) {\n"
    << check_q << "    jacobian.derived().resize(3 * num_tips, dof);\n"
    << "    program<k_all_tips, false, true>(q, jacobian, jacobian);\n  }\n\n";
  h << "  template <class DerivedQ>\n"
    << "  static Eigen::Matrix<typename DerivedQ::Scalar, 3 * num_tips, dof> tip_jacobian(const Eigen::MatrixBase<DerivedQ>& q) {\n"
    << "    Eigen::Matrix<typename DerivedQ::Scalar, 3 * num_tips, dof> jacobian;\n"
    << "    tip_jacobian(q, jacobian);\n    return jacobian;\n  }\n\n";
  h << "  /// tip_positions and tip_jacobian in one pass, sharing the forward kinematics.\n"
    << "  template <class DerivedQ, class DerivedP, class DerivedJ>\n"
    << "  static void tip_positions_and_jacobian(const Eigen::MatrixBase<DerivedQ>& q, Eigen::MatrixBase<DerivedP>& positions,\n"
    << "                                         Eigen::MatrixBase<DerivedJ>& jacobian) {\n"
    << check_q << "    positions.derived().resize(3, num_tips);\n    jacobian.derived().resize(3 * num_tips, dof);\n"
    << "    program<k_all_tips, true, true>(q, positions, jacobian);\n  }\n\n";

  h << "  /// Pose of tip `tip` (0 <= tip < num_tips) in the root frame.\n"
    << "  template <class DerivedQ>\n"
    << "  static void tip_pose(const Eigen::MatrixBase<DerivedQ>& q, int tip, " << pose_type << "& pose) {\n"
    << check_q << check_tip << "    pose.makeAffine();\n"
    << "    one_tip<true, false>(q, tip, pose, pose);\n  }\n\n";
  h << "  /// The pose of tip `tip` and, from the same pass, its frame Jacobian J_pose_q (6 x dof, as\n"
    << "  /// tip_frame_jacobian): the Jacobian as an optional output of the function that computes the pose.\n"
    << "  template <class DerivedQ, class DerivedJ>\n"
    << "  static void tip_pose(const Eigen::MatrixBase<DerivedQ>& q, int tip, " << pose_type << "& pose,\n"
    << "                       Eigen::MatrixBase<DerivedJ>& J_pose_q) {\n"
    << check_q << check_tip << "    pose.makeAffine();\n    J_pose_q.derived().resize(6, dof);\n"
    << "    one_tip<true, true>(q, tip, pose, J_pose_q);\n  }\n\n";
  h << "  template <class DerivedQ>\n"
    << "  static " << pose_type << " tip_pose(const Eigen::MatrixBase<DerivedQ>& q, int tip) {\n"
    << "    " << pose_type << " pose;\n"
    << "    tip_pose(q, tip, pose);\n    return pose;\n  }\n\n";

  h << "  /// Frame Jacobian of tip `tip`, 6 x dof in the root frame: rows 0-2 the linear velocity of the tip's\n"
    << "  /// origin, rows 3-5 the angular velocity (KDL's convention).\n"
    << "  template <class DerivedQ, class DerivedJ>\n"
    << "  static void tip_frame_jacobian(const Eigen::MatrixBase<DerivedQ>& q, int tip, Eigen::MatrixBase<DerivedJ>& jacobian) {\n"
    << check_q << check_tip << "    jacobian.derived().resize(6, dof);\n"
    << "    one_tip<false, true>(q, tip, jacobian, jacobian);\n  }\n\n";
  h << "  template <class DerivedQ>\n"
    << "  static Eigen::Matrix<typename DerivedQ::Scalar, 6, dof> tip_frame_jacobian(const Eigen::MatrixBase<DerivedQ>& q, int tip) {\n"
    << "    Eigen::Matrix<typename DerivedQ::Scalar, 6, dof> jacobian;\n"
    << "    tip_frame_jacobian(q, tip, jacobian);\n    return jacobian;\n  }\n\n";

  h << "  /// Pose of every link in the root frame, in link_names order.\n"
    << "  template <class DerivedQ>\n"
    << "  static void link_poses(const Eigen::MatrixBase<DerivedQ>& q,\n"
    << "                         std::array<" << pose_type << ", num_links>& poses) {\n"
    << check_q << "    for (auto& pose : poses) pose.makeAffine();\n"
    << "    program<k_link_poses, true, false>(q, poses, poses);\n  }\n\n";

  h << " private:\n"
    << "  static constexpr int k_link_poses = -2;  // program's Tip: every link's pose\n"
    << "  static constexpr int k_all_tips = -1;    // program's Tip: all tips' positions and stacked Jacobian\n\n";
  h << "  template <bool Value, bool Jacobian, class DerivedQ, class V, class J>\n"
    << "  static void one_tip(const Eigen::MatrixBase<DerivedQ>& q, int tip, V& value, J& jacobian) {\n"
    << "    switch (tip) {\n";
  for (int t = 0; t < ntips; ++t)
    h << "      " << (t + 1 < ntips ? "case " + std::to_string(t) + ":" : "default:") << " return program<" << t
      << ", Value, Jacobian>(q, value, jacobian);  // " << one_line(tip_names[t]) << "\n";
  h << "    }\n  }\n\n";
  h << "  /// The kinematics, generated once for every function above: the sin and cos of the joint angles,\n"
    << "  /// every value any function needs, then the outputs. Tip selects the outputs (k_link_poses,\n"
    << "  /// k_all_tips or a tip index), Value and Jacobian which of them (for a tip: its pose and its frame\n"
    << "  /// Jacobian). Each instantiation compiles only the statements its outputs need. Not inlined: inlined\n"
    << "  /// into a caller's loop it measured slower than the call.\n"
    << "  template <int Tip, bool Value, bool Jacobian, class DerivedQ, class V, class J>\n"
    << "  [[gnu::noinline]] static void program(const Eigen::MatrixBase<DerivedQ>& q, V& value, J& jacobian) {\n"
    << e.program(blocks, in2) << "  }\n";
  h << "};\n\n";
  h << "static_assert(hudor::RobotModel<" << o.class_name << ">);\n\n";
  h << "}  // namespace " << o.name_space << "\n";
  return h.str();
}

}  // namespace hudor::codegen

