#pragma once
// A MuJoCo scene built from the robot's URDF (the single source of truth: MuJoCo compiles it,
// nothing is copied by hand), a table, the RGB camera, an ArUco marker on the table and the task's
// objects. Generated files (robot.urdf with MuJoCo's compiler extension, robot.xml, scene.xml and
// the marker PNG) go to SceneOptions::work_dir, where they can be inspected.
//
// World frame: z up, the table top at z = 0. The robot base sits at H_RW (robot base to world).
// Joint position actuators track targets with gravity and Coriolis compensation of the actuated
// joints (as the JACO's and the Allegro's own controllers do), PD gains from the effort limits.
// Collision classes: the robot (and the simulated human hand) collide with the table and the
// objects but not with themselves.

#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "hudor/core/files.hpp"
#include "hudor/env/environment.hpp"
#include "hudor/sim/aruco_texture.hpp"
#include "hudor/sim/error.hpp"

namespace hudor::sim {

/// A fixed camera looking at a point; the image is width x height with square pixels.
struct CameraSpec {
  // Facing the robot across the table from the person's side: the image's right is world +y.
  Eigen::Vector3d position_m{0.55, 0.0, 0.6};
  Eigen::Vector3d look_at_m{-0.05, 0.0, 0.0};
  double fovy_deg = 45.0;
  int width = 480;
  int height = 480;
};

/// The table: a box whose top face is z = 0.
struct TableSpec {
  Eigen::Vector2d centre_xy_m{-0.1, 0.0};
  Eigen::Vector2d size_m{1.3, 1.0};
  double thickness_m = 0.04;
  double height_m = 0.75;  // of the top above the room's floor
  Eigen::Vector4d rgba{0.62, 0.62, 0.6, 1.0};  // unsaturated, so the colour masks ignore it
  double friction = 0.6;
};

/// A position actuator on one joint: force = kp (target - q) - damping qdot, |force| <= force_limit.
struct ActuatorSpec {
  std::string joint;
  double kp = 0.0;           // N m / rad
  double force_limit = 0.0;  // N m
  double armature = 0.0;     // kg m^2, the motor's reflected inertia
};

/// The task-specific part of a scene, as MJCF fragments (units m, kg, rad).
struct SceneContent {
  std::string asset_xml;      // inside <asset>
  std::string worldbody_xml;  // inside <worldbody>
  std::string contact_xml;    // inside <contact> (excludes, pairs)
  std::string equality_xml;   // inside <equality> (welds, e.g. the human hand's)
  std::vector<std::string> free_bodies;  // bodies with a free joint that reset() may place
};

struct SceneOptions {
  std::filesystem::path robot_urdf;  // e.g. robots/jaco_allegro.urdf
  std::filesystem::path work_dir;    // generated files go here (created if missing)
  Eigen::Isometry3d H_RW = default_robot_base_pose();
  TableSpec table;
  CameraSpec camera;
  ArucoMarkerSpec marker;
  Eigen::Vector2d marker_xy_m{0.2, -0.2};  // centre on the table top (the image's bottom left)
  double marker_yaw_rad = 0.0;
  double timestep_s = 0.002;
  /// MuJoCo's integrator. Semi-implicit Euler integrates the joints' damping implicitly (the stiff
  /// term of the position servos); "implicit" also linearises the Coriolis and centrifugal forces
  /// in velocity, which made a step 2.2-2.3x as costly (docs/performance.md) for the same task outcomes
  /// (tests/experiment/test_episode_outcomes.cpp).
  enum class Integrator { euler, implicit };
  Integrator integrator = Integrator::euler;
  double impratio = 10.0;  // frictional-to-normal impedance: firm (non-creeping) friction, for grasps
  double damping_ratio = 1.0;  // of each actuated joint about the home configuration
  Eigen::Vector4d robot_rgba{0.22, 0.22, 0.25, 1.0};

  /// H_MW of the table's ArUco marker (marker -> world): its centre on the table top, its x and y
  /// (OpenCV's marker frame: x right, y up, z out of the table) the world's turned by marker_yaw_rad.
  [[nodiscard]] Eigen::Isometry3d marker_pose() const {
    Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
    h.linear() = Eigen::AngleAxisd(marker_yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    h.translation() = Eigen::Vector3d(marker_xy_m.x(), marker_xy_m.y(), 0.0004);
    return h;
  }

  /// The JACO base on the table, 0.45 m behind the table centre, facing +x.
  static Eigen::Isometry3d default_robot_base_pose() {
    Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
    h.translation() = Eigen::Vector3d(-0.45, 0.0, 0.0);
    return h;
  }
};

namespace internal {

inline std::string fmt(double v) {
  std::ostringstream out;
  out << std::setprecision(12) << v;
  return out.str();
}
template <class Derived>
std::string fmt(const Eigen::MatrixBase<Derived>& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) out += ' ';
    out += fmt(v(i));
  }
  return out;
}
// MuJoCo quaternion (w x y z) of a rotation matrix.
inline std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return fmt(q.w()) + " " + fmt(q.x()) + " " + fmt(q.y()) + " " + fmt(q.z());
}

inline std::string read_text(const std::filesystem::path& file) {
  check_input_file<SimError>(file);  // a FIFO would block, a device is no robot
  std::ifstream in(file);
  if (!in) throw SimError(file.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}
inline void write_text(const std::filesystem::path& file, const std::string& text) {
  write_file<SimError>(file, text);  // in the scene's scratch folder; a full disk or a file-size limit named with its reason
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

/// MuJoCo 2.2's XML compiler keeps the last model it loaded in a global, which mj_saveLastXML
/// writes: two threads compiling at once mix their models (measured: two environments made on two
/// threads, one scene failed with "repeated name in body array" as the other's cube had reached its
/// robot.xml). A load, and a load with its save, hold this lock.
inline std::mutex& compiler_mutex() {
  static std::mutex m;
  return m;
}

/// The compiled model of file (a scene generated from source, the file a user named). The caller
/// holds compiler_mutex().
inline std::unique_ptr<mjModel, ModelDeleter> load_model_locked(const std::filesystem::path& file, const std::filesystem::path& source) {
  char error[1024] = "";
  mjModel* m = mj_loadXML(file.string().c_str(), nullptr, error, sizeof error);
  if (m == nullptr) throw SimError(source.string() + ": MuJoCo cannot compile the scene built from it (" + file.filename().string() + "): " + join_lines(error));
  return std::unique_ptr<mjModel, ModelDeleter>(m);
}
inline std::unique_ptr<mjModel, ModelDeleter> load_model(const std::filesystem::path& file, const std::filesystem::path& source) {
  const std::lock_guard lock(compiler_mutex());
  return load_model_locked(file, source);
}

// The URDF with MuJoCo's compiler extension (keep every link as a body, drop visuals: the
// collision primitives are drawn) and a fixed joint placing the root link at H_RW.
inline std::string urdf_for_mujoco(const std::string& urdf, const std::filesystem::path& file, const Eigen::Isometry3d& H_RW) {
  const auto robot = urdf.find("<robot");
  const auto open_end = robot == std::string::npos ? robot : urdf.find('>', robot);
  if (open_end == std::string::npos) throw SimError(file.string() + ": no <robot> element");
  if (urdf.find("name=\"world\"") != std::string::npos)
    throw SimError(file.string() + ": already has a link named 'world'; the scene places the root link itself");
  const auto root = urdf.find("<link name=\"", open_end);
  if (root == std::string::npos) throw SimError(file.string() + ": no <link>");
  const auto root_name_start = root + 12;
  const std::string root_name = urdf.substr(root_name_start, urdf.find('"', root_name_start) - root_name_start);
  // The first link is the root in the project's URDFs; MuJoCo rejects the file otherwise (two roots).
  const Eigen::Vector3d ypr = H_RW.linear().eulerAngles(2, 1, 0);
  std::ostringstream ext;
  ext << "\n  <mujoco><compiler fusestatic=\"false\" discardvisual=\"true\" strippath=\"false\"/></mujoco>\n"
      << "  <link name=\"world\"/>\n"
      << "  <joint name=\"hudor_world_to_" << root_name << "\" type=\"fixed\"><parent link=\"world\"/><child link=\""
      << root_name << "\"/><origin xyz=\"" << fmt(Eigen::Vector3d(H_RW.translation())) << "\" rpy=\"" << fmt(ypr[2]) << " "
      << fmt(ypr[1]) << " " << fmt(ypr[0]) << "\"/></joint>\n";
  std::string out = urdf;
  out.insert(open_end + 1, ext.str());
  return out;
}

// MuJoCo's camera: looking along -z with y up; xyaxes gives its x and y axes in the world.
inline std::string camera_xyaxes(const CameraSpec& cam) {
  const Eigen::Vector3d forward = (cam.look_at_m - cam.position_m).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(forward.dot(up)) > 0.999) up = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = forward.cross(up).normalized();
  const Eigen::Vector3d y = (-forward).cross(x);
  return fmt(x) + " " + fmt(y);
}

}  // namespace internal

/// Writes work_dir/scene.xml (and robot.urdf, robot.xml, the marker PNG) for the options and
/// content; returns the path of scene.xml.
inline std::filesystem::path write_scene_xml(const SceneOptions& options, const SceneContent& content,
                                             const std::vector<ActuatorSpec>& actuators) {
  using internal::fmt;
  std::filesystem::create_directories(options.work_dir);
  const std::filesystem::path urdf_out = options.work_dir / "robot.urdf";
  internal::write_text(urdf_out, internal::urdf_for_mujoco(internal::read_text(options.robot_urdf), options.robot_urdf, options.H_RW));
  {
    const std::lock_guard lock(internal::compiler_mutex());  // the load and the save of its model
    auto robot = internal::load_model_locked(urdf_out, options.robot_urdf);
    char error[1024] = "";
    if (!mj_saveLastXML((options.work_dir / "robot.xml").string().c_str(), robot.get(), error, sizeof error))
      throw SimError((options.work_dir / "robot.xml").string() + ": cannot write: " + error);
  }
  const std::string marker_png = "aruco_" + std::to_string(options.marker.id) + ".png";
  write_aruco_marker_png(options.work_dir / marker_png, options.marker);

  const CameraSpec& cam = options.camera;
  const TableSpec& table = options.table;
  std::ostringstream xml;
  xml << "<mujoco model=\"hudor_scene\">\n"
      << "  <include file=\"robot.xml\"/>\n"
      << "  <option timestep=\"" << fmt(options.timestep_s) << "\" integrator=\"" << (options.integrator == SceneOptions::Integrator::euler ? "Euler" : "implicit") << "\" cone=\"elliptic\" impratio=\"" << fmt(options.impratio) << "\"/>\n"
      << "  <visual>\n"
      << "    <global offwidth=\"" << cam.width << "\" offheight=\"" << cam.height << "\"/>\n"
      << "    <quality shadowsize=\"0\" offsamples=\"0\"/>\n"
      << "    <headlight ambient=\"0.45 0.45 0.45\" diffuse=\"0.35 0.35 0.35\" specular=\"0 0 0\"/>\n"
      << "    <map znear=\"0.01\" zfar=\"20\"/>\n"
      << "  </visual>\n"
      << "  <asset>\n"
      << "    <texture name=\"aruco\" type=\"2d\" file=\"" << marker_png << "\"/>\n"
      << "    <material name=\"aruco\" texture=\"aruco\" texrepeat=\"1 1\" texuniform=\"false\" specular=\"0\" shininess=\"0\" reflectance=\"0\"/>\n"
      << content.asset_xml << "  </asset>\n"
      << "  <worldbody>\n"
      << "    <light name=\"sun\" directional=\"true\" pos=\"0 0 3\" dir=\"0.2 0.3 -1\" diffuse=\"0.45 0.45 0.45\" specular=\"0 0 0\" castshadow=\"false\"/>\n"
      << "    <geom name=\"table\" type=\"box\" size=\"" << fmt(table.size_m.x() / 2) << " " << fmt(table.size_m.y() / 2) << " "
      << fmt(table.thickness_m / 2) << "\" pos=\"" << fmt(table.centre_xy_m.x()) << " " << fmt(table.centre_xy_m.y()) << " "
      << fmt(-table.thickness_m / 2) << "\" rgba=\"" << fmt(table.rgba) << "\" friction=\"" << fmt(table.friction)
      << " 0.005 0.0001\" contype=\"1\" conaffinity=\"3\"/>\n"
      // The room's floor below the table: what falls off the table comes to rest there.
      << "    <geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" pos=\"0 0 " << fmt(-table.height_m) << "\" rgba=\"0.4 0.4 0.4 1\" contype=\"1\" conaffinity=\"3\"/>\n"
      << "    <geom name=\"aruco_marker\" type=\"plane\" size=\"" << fmt(options.marker.textured_side_m() / 2) << " "
      << fmt(options.marker.textured_side_m() / 2) << " 0.01\" pos=\"" << fmt(options.marker_xy_m.x()) << " "
      << fmt(options.marker_xy_m.y()) << " 0.0004\" quat=\""
      << internal::quat(Eigen::AngleAxisd(options.marker_yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix())
      << "\" material=\"aruco\" contype=\"0\" conaffinity=\"0\"/>\n"
      << "    <camera name=\"rgb\" pos=\"" << fmt(cam.position_m) << "\" xyaxes=\"" << internal::camera_xyaxes(cam) << "\" fovy=\""
      << fmt(cam.fovy_deg) << "\"/>\n"
      << content.worldbody_xml << "  </worldbody>\n";
  if (!content.contact_xml.empty()) xml << "  <contact>\n" << content.contact_xml << "  </contact>\n";
  if (!content.equality_xml.empty()) xml << "  <equality>\n" << content.equality_xml << "  </equality>\n";
  xml << "  <actuator>\n";
  for (const ActuatorSpec& a : actuators)
    xml << "    <position name=\"" << a.joint << "\" joint=\"" << a.joint << "\" kp=\"" << fmt(a.kp)
        << "\" forcelimited=\"true\" forcerange=\"" << fmt(-a.force_limit) << " " << fmt(a.force_limit) << "\"/>\n";
  xml << "  </actuator>\n</mujoco>\n";
  const std::filesystem::path scene = options.work_dir / "scene.xml";
  internal::write_text(scene, xml.str());
  return scene;
}

/// The compiled scene: model, data, the actuated joints, physics stepping with compensation.
class MujocoScene {
 public:
  MujocoScene(const SceneOptions& options, const SceneContent& content, const std::vector<ActuatorSpec>& actuators)
      : options_(options), content_(content) {
    if (!(options.timestep_s > 0.0)) throw SimError("SceneOptions: timestep_s = " + internal::fmt(options.timestep_s));
    model_ = internal::load_model(write_scene_xml(options, content, actuators), options.robot_urdf);
    data_.reset(mj_makeData(model_.get()));
    const int root = body_id(robot_root_name());
    for (const ActuatorSpec& a : actuators) {
      const int j = named_id(mjOBJ_JOINT, a.joint);
      joint_qpos_.push_back(model_->jnt_qposadr[j]);
      joint_dof_.push_back(model_->jnt_dofadr[j]);
      actuator_.push_back(named_id(mjOBJ_ACTUATOR, a.joint));
      model_->dof_armature[model_->jnt_dofadr[j]] = a.armature;
      model_->dof_frictionloss[model_->jnt_dofadr[j]] = 0.0;  // the URDF's <dynamics> friction is not a simulation parameter
      kp_.push_back(a.kp);
    }
    for (int g = 0; g < model_->ngeom; ++g) {
      if (!is_descendant(model_->geom_bodyid[g], root)) continue;
      model_->geom_contype[g] = 2;
      model_->geom_conaffinity[g] = 1;
      for (int c = 0; c < 4; ++c) model_->geom_rgba[4 * g + c] = static_cast<float>(options.robot_rgba[c]);
    }
    camera_id_ = named_id(mjOBJ_CAMERA, "rgb");
    mj_forward(model_.get(), data_.get());
  }

  [[nodiscard]] const mjModel* model() const { return model_.get(); }
  [[nodiscard]] mjModel* model() { return model_.get(); }
  [[nodiscard]] mjData* data() { return data_.get(); }
  [[nodiscard]] const mjData* data() const { return data_.get(); }
  [[nodiscard]] const SceneOptions& options() const { return options_; }
  [[nodiscard]] const SceneContent& content() const { return content_; }
  [[nodiscard]] int num_actuated() const { return static_cast<int>(joint_qpos_.size()); }
  [[nodiscard]] int camera_id() const { return camera_id_; }
  [[nodiscard]] double time_s() const { return data_->time; }

  /// The id of a named object; throws SimError naming the kind and the name if it is absent.
  [[nodiscard]] int named_id(mjtObj type, const std::string& name) const {
    const int id = mj_name2id(model_.get(), type, name.c_str());
    if (id < 0) throw SimError("MujocoScene: no " + std::string(kind_name(type)) + " named '" + name + "' in the scene");
    return id;
  }
  [[nodiscard]] int body_id(const std::string& name) const { return named_id(mjOBJ_BODY, name); }

  /// Positions of the actuated joints (rad), in the order of the ActuatorSpecs.
  [[nodiscard]] Eigen::VectorXd joint_positions() const {
    Eigen::VectorXd q(num_actuated());
    for (int i = 0; i < num_actuated(); ++i) q[i] = data_->qpos[joint_qpos_[static_cast<std::size_t>(i)]];
    return q;
  }
  [[nodiscard]] Eigen::VectorXd joint_velocities() const {
    Eigen::VectorXd v(num_actuated());
    for (int i = 0; i < num_actuated(); ++i) v[i] = data_->qvel[joint_dof_[static_cast<std::size_t>(i)]];
    return v;
  }
  /// Places the actuated joints at q (rad) at rest, targets at q; call forward() after all changes.
  template <class Derived>
  void set_joint_positions(const Eigen::MatrixBase<Derived>& q) {
    for (int i = 0; i < num_actuated(); ++i) {
      data_->qpos[joint_qpos_[static_cast<std::size_t>(i)]] = q[i];
      data_->qvel[joint_dof_[static_cast<std::size_t>(i)]] = 0.0;
      data_->ctrl[actuator_[static_cast<std::size_t>(i)]] = q[i];
    }
  }
  /// Joint position targets (rad) for the actuators.
  template <class Derived>
  void set_joint_targets(const Eigen::MatrixBase<Derived>& q_target) {
    for (int i = 0; i < num_actuated(); ++i) data_->ctrl[actuator_[static_cast<std::size_t>(i)]] = q_target[i];
  }
  /// Sets each actuated joint's damping to damping_ratio times critical about the current
  /// configuration (diagonal of the joint-space inertia, armature included).
  void tune_damping() {
    mj_forward(model_.get(), data_.get());
    std::vector<mjtNum> mass(static_cast<std::size_t>(model_->nv) * model_->nv);
    mj_fullM(model_.get(), mass.data(), data_->qM);
    for (int i = 0; i < num_actuated(); ++i) {
      const int dof = joint_dof_[static_cast<std::size_t>(i)];
      const double inertia = mass[static_cast<std::size_t>(dof) * model_->nv + dof];
      model_->dof_damping[dof] = 2.0 * options_.damping_ratio * std::sqrt(kp_[static_cast<std::size_t>(i)] * inertia);
    }
  }
  /// Places a free body at H_OW (object to world), at rest.
  void set_free_body_pose(const std::string& body, const Eigen::Isometry3d& H_OW) {
    const int b = body_id(body);
    const int j = model_->body_jntadr[b];
    if (j < 0 || model_->jnt_type[j] != mjJNT_FREE) throw SimError("MujocoScene: body '" + body + "' has no free joint");
    mjtNum* qpos = data_->qpos + model_->jnt_qposadr[j];
    const Eigen::Quaterniond q(H_OW.linear());
    for (int a = 0; a < 3; ++a) qpos[a] = H_OW.translation()[a];
    qpos[3] = q.w();
    qpos[4] = q.x();
    qpos[5] = q.y();
    qpos[6] = q.z();
    for (int a = 0; a < 6; ++a) data_->qvel[model_->jnt_dofadr[j] + a] = 0.0;
  }
  /// A body's pose in the world (after forward() or a step).
  [[nodiscard]] Eigen::Isometry3d body_pose(const std::string& body) const { return body_pose(body_id(body)); }
  [[nodiscard]] Eigen::Isometry3d body_pose(int b) const {
    Eigen::Isometry3d h = Eigen::Isometry3d::Identity();
    h.translation() = Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * b);
    h.linear() = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(data_->xmat + 9 * b);
    return h;
  }
  void forward() { mj_forward(model_.get(), data_.get()); }

  /// One physics step; the actuated joints get their bias forces (gravity, Coriolis) compensated.
  void step() {
    mj_step1(model_.get(), data_.get());
    for (int dof : joint_dof_) data_->qfrc_applied[dof] = data_->qfrc_bias[dof];
    mj_step2(model_.get(), data_.get());
  }

  /// The camera's intrinsics (square pixels, principal point at the image centre) and H_CW
  /// (OpenCV camera axes: x right, y down, z forward).
  [[nodiscard]] env::CameraInfo camera_info() const {
    const CameraSpec& cam = options_.camera;
    env::CameraInfo info;
    const double fy = 0.5 * cam.height / std::tan(0.5 * model_->cam_fovy[camera_id_] * M_PI / 180.0);
    info.intrinsics = {cam.width, cam.height, fy, fy, 0.5 * cam.width - 0.5, 0.5 * cam.height - 0.5, {}};
    const Eigen::Matrix3d mujoco_axes = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(model_->cam_mat0 + 9 * camera_id_);
    info.H_CW.linear() = mujoco_axes * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    info.H_CW.translation() = Eigen::Map<const Eigen::Vector3d>(model_->cam_pos0 + 3 * camera_id_);
    return info;
  }

  /// H_MW of the ArUco marker (SceneOptions::marker_pose).
  [[nodiscard]] Eigen::Isometry3d marker_pose() const { return options_.marker_pose(); }

 private:
  static const char* kind_name(mjtObj type) {
    switch (type) {
      case mjOBJ_BODY: return "body";
      case mjOBJ_JOINT: return "joint";
      case mjOBJ_ACTUATOR: return "actuator";
      case mjOBJ_CAMERA: return "camera";
      case mjOBJ_GEOM: return "geom";
      case mjOBJ_SITE: return "site";
      default: return "object";
    }
  }
  [[nodiscard]] std::string robot_root_name() const {
    // The body the world-to-root fixed joint created: the first child of the world body.
    for (int b = 1; b < model_->nbody; ++b)
      if (model_->body_parentid[b] == 0) return mj_id2name(model_.get(), mjOBJ_BODY, b);
    throw SimError("MujocoScene: the robot has no root body");
  }
  [[nodiscard]] bool is_descendant(int body, int ancestor) const {
    while (body > 0) {
      if (body == ancestor) return true;
      body = model_->body_parentid[body];
    }
    return body == ancestor;
  }

  SceneOptions options_;
  SceneContent content_;
  std::unique_ptr<mjModel, internal::ModelDeleter> model_;
  std::unique_ptr<mjData, internal::DataDeleter> data_;
  std::vector<int> joint_qpos_;
  std::vector<int> joint_dof_;
  std::vector<int> actuator_;
  std::vector<double> kp_;
  int camera_id_ = -1;
};

}  // namespace hudor::sim
