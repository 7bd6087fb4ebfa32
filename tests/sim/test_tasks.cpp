// The simulated tasks' scenes: task files, object starts, rendering, the safety layer, the
// card's box and floor, stages. The human demonstration, the replay and the gap diagnostic built
// on them are the experiment stage's (tests/experiment/test_human_demo.cpp).
#include <catch2/catch.hpp>

#include <fstream>
#include <functional>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "hudor/env/safety.hpp"
#include "hudor/tracking/mask.hpp"
#include "task_scene.hpp"

using hudor::test::description;
using hudor::test::JacoAllegro;
using hudor::test::SimEnv;
using hudor::test::TaskScene;
namespace sim = hudor::sim;

TEST_CASE("the four task description files load with the paper's initial object areas", "[sim][tasks]") {
  // The paper's areas: bread 15 x 10 cm, card and music box 10 x 10, paper 15 x 15.
  const std::map<std::string, Eigen::Vector2d> areas_cm{{"paper_sliding", {15, 15}},
                                                        {"bread_picking", {15, 10}},
                                                        {"card_sliding", {10, 10}},
                                                        {"music_box_opening", {10, 10}}};
  for (const char* name : sim::k_task_names) {
    const auto d = description(name);
    CHECK(d.task == name);
    CHECK((100.0 * d.area_size_m - areas_cm.at(name)).norm() < 1e-12);
    CHECK(d.residual_limit_m > 0.0);
    CHECK(d.exploration_mask.sum() > 0.0);
    CHECK(d.max_episode_steps == 120);
  }
}

TEST_CASE("a task description with a wrong field names the file and the field", "[sim][tasks]") {
  const auto dir = hudor::test::binary_dir() / "test_scratch" / "sim";
  std::filesystem::create_directories(dir);
  std::ifstream in(hudor::test::source_dir() / "tasks" / "paper_sliding.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["exploration"]["offset_mask"] = {1, 0, 1};
  std::ofstream(dir / "bad_task.json") << j.dump();
  CHECK_THROWS_WITH(sim::load_task_description(dir / "bad_task.json"),
                    Catch::Contains("bad_task.json") && Catch::Contains("exploration.offset_mask"));
}

TEST_CASE("a task's optional policy and training settings load, default when absent and are refused when wrong", "[sim][tasks]") {
  // Absent in every task file: the paper's per-step, per-fingertip residual and hudor-train's own
  // defaults (the held variant is hudor-train --policy held, not a task's setting).
  for (const char* name : sim::k_task_names) {
    const auto task = description(name);
    CHECK(task.action_repeat == 1);
    CHECK_FALSE(task.shared_axes);
    CHECK_FALSE(task.updates_per_step.has_value());
    CHECK_FALSE(task.terminal_episode_end.has_value());
  }
  const auto dir = hudor::test::binary_dir() / "test_scratch" / "sim";
  std::filesystem::create_directories(dir);
  {
    std::ifstream in(hudor::test::source_dir() / "tasks" / "card_sliding.json");
    nlohmann::json j = nlohmann::json::parse(in);
    j["exploration"]["shared_axes"] = true;
    j["exploration"]["action_repeat"] = 30;
    j["training"] = {{"updates_per_step", 16}, {"episode_end", "terminal"}};
    std::ofstream(dir / "held_card.json") << j.dump();
    const auto card = sim::load_task_description(dir / "held_card.json");
    CHECK(card.action_repeat == 30);
    CHECK(card.shared_axes);
    CHECK(card.updates_per_step == 16);
    CHECK(card.terminal_episode_end == true);
  }
  const auto refused = [&](const std::string& field, const nlohmann::json& value) {
    std::ifstream in(hudor::test::source_dir() / "tasks" / "paper_sliding.json");
    nlohmann::json j = nlohmann::json::parse(in);
    const auto dot = field.find('.');
    j[field.substr(0, dot)][field.substr(dot + 1)] = value;
    const auto file = dir / "bad_optional_task.json";
    std::ofstream(file) << j.dump();
    INFO(field << " = " << value.dump());
    CHECK_THROWS_WITH(sim::load_task_description(file), Catch::Contains("bad_optional_task.json") && Catch::Contains(field));
  };
  refused("exploration.action_repeat", 0);
  refused("exploration.action_repeat", 2.5);
  refused("exploration.shared_axes", "yes");
  refused("training.updates_per_step", 0);
  refused("training.updates_per_step", 65);
  refused("training.episode_end", "never");
  refused("object.support_mask_hsv", 7);
}

TEST_CASE("the music box's lid is measured on its box: only its task file names a support mask", "[sim][tasks]") {
  for (const char* name : sim::k_task_names) {
    INFO(name);
    const auto task = description(name);
    CHECK(task.support_mask_hsv.has_value() == (std::string(name) == "music_box_opening"));
  }
}

TEST_CASE("initial object poses are drawn over the task's area and depend on the seed", "[sim][tasks]") {
  const auto task = sim::make_task(description("paper_sliding"));
  hudor::SplitMix64 a(1), b(2);
  const auto first = task->sample_initial_objects(a);
  const auto second = task->sample_initial_objects(b);
  REQUIRE(first.size() == 1);
  CHECK(first[0].name == "paper");
  CHECK((first[0].H_OW.translation() - second[0].H_OW.translation()).norm() > 1e-6);
  hudor::SplitMix64 rng(3);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p = task->sample_initial_objects(rng).front().H_OW.translation();
    const Eigen::Vector2d offset = (p.head<2>() - task->description().area_centre_m).cwiseAbs();
    CHECK(offset.x() <= 0.5 * task->description().area_size_m.x());
    CHECK(offset.y() <= 0.5 * task->description().area_size_m.y());
  }
}

TEST_CASE("an object start is the same on every platform: two exact uniforms of SplitMix64", "[sim][tasks]") {
  // The paper's area is 15 x 15 cm about (0.04, -0.08) m; dev start 0 (seed 1000000) and test start 0
  // (seed 5000000) draw u, v = (-0.093549918706233193, 0.3244650589561402) and
  // (0.47298220039394046, -0.05805080685990005): integer arithmetic and one exact scaling, the same
  // everywhere (the margin is for the task file's centimetres turned into metres).
  const auto task = sim::make_task(description("paper_sliding"));
  hudor::SplitMix64 dev(1000000), test(5000000);
  const Eigen::Vector3d d = task->sample_initial_objects(dev).front().H_OW.translation();
  const Eigen::Vector3d t = task->sample_initial_objects(test).front().H_OW.translation();
  CHECK(d.x() == Approx(0.04 + 0.15 * -0.093549918706233193).margin(1e-15));
  CHECK(d.y() == Approx(-0.08 + 0.15 * 0.3244650589561402).margin(1e-15));
  CHECK(t.x() == Approx(0.04 + 0.15 * 0.47298220039394046).margin(1e-15));
  CHECK(t.y() == Approx(-0.08 + 0.15 * -0.05805080685990005).margin(1e-15));
}

TEST_CASE("the demonstration's first frame shows the paper under its colour mask", "[sim][tasks][render]") {
  TaskScene scene("paper_sliding");
  hudor::SplitMix64 rng(2);
  scene.env.reset({SimEnv::default_home_configuration(), scene.task->sample_initial_objects(rng)});
  cv::Mat hsv;
  cv::cvtColor(hudor::test::as_mat(scene.env.camera_frame().image), hsv, cv::COLOR_RGB2HSV);
  cv::Mat mask;
  cv::inRange(hsv, cv::Scalar(100, 80, 60), cv::Scalar(125, 255, 255), mask);  // blue hues (OpenCV H in 0..180)
  const cv::Moments m = cv::moments(mask, true);
  REQUIRE(m.m00 > 1000);
  // The mask's centroid sits near the projection of the sheet's centre.
  const auto cam = scene.env.camera();
  const Eigen::Vector3d c = cam.H_CW.inverse() * scene.env.scene().body_pose("paper").translation();
  const Eigen::Vector2d uv = cam.intrinsics.project(c);
  CHECK((Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00) - uv).norm() < 10.0);
}

TEST_CASE("the robot is driven through the safety layer in every simulated task scene", "[sim][tasks][safety]") {
  for (const char* name : sim::k_task_names) {
    TaskScene scene(name);
    const auto q_home = hudor::test::hand_over_table(scene.env.robot_base_pose());
    hudor::SplitMix64 rng(4);
    scene.env.reset({q_home, scene.task->sample_initial_objects(rng)});
    hudor::env::SafetyLayer safe(scene.env, hudor::env::SafetyLimits<JacoAllegro>::from_model(scene.env.control_period_s(), 0.5));
    auto target = q_home;
    for (int k = 0; k < 3; ++k) {
      target[0] += 0.4 * 0.5 * JacoAllegro::velocity_limits[0] * scene.env.control_period_s();
      CHECK(safe.send_joint_targets(target).forwarded());
    }
    target[0] += 0.1;  // faster than half the limit over one period
    CHECK(safe.send_joint_targets(target).refused());
    CHECK((scene.env.observe().q - safe.hold_target()).cwiseAbs().maxCoeff() < 0.02);
  }
}

namespace {

// The scene's object at a drawn start fills its colour mask (speckles included) and nothing far from it.
void check_object_fills_its_mask(TaskScene& scene, const std::string& name) {
  hudor::SplitMix64 rng(2);
  const auto objects = scene.task->sample_initial_objects(rng);
  scene.env.reset({SimEnv::default_home_configuration(), objects});
  const cv::Mat rgb = hudor::test::as_mat(scene.env.camera_frame().image);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  const cv::Mat mask = hudor::tracking::hsv_in_range(bgr, hudor::tracking::parse_hsv_range(scene.task->description().mask_hsv));
  // The object's silhouette: where its geoms project. The mask covers nearly all of it (the
  // texture's darker speckles are the same hue) and nothing far from it.
  const auto cam = scene.env.camera();
  // The centre of the object body's geoms (a lid's body frame is its hinge, not its middle).
  const auto& sc = scene.env.scene();
  const int body = sc.body_id(scene.task->description().object_body);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int geoms = 0;
  for (int g = 0; g < sc.model()->ngeom; ++g)
    if (sc.model()->geom_bodyid[g] == body) {
      centre += Eigen::Map<const Eigen::Vector3d>(sc.data()->geom_xpos + 3 * g);
      ++geoms;
    }
  REQUIRE(geoms > 0);
  const Eigen::Vector3d c = cam.H_CW.inverse() * (centre / geoms);
  const Eigen::Vector2d uv = cam.intrinsics.project(c);
  const cv::Moments m = cv::moments(mask, true);
  INFO(name << ": " << m.m00 << " mask pixels");
  REQUIRE(m.m00 > 300);
  CHECK((Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00) - uv).norm() < 20.0);
  // Texture: the object's pixels in the mask vary (a point tracker has something to hold).
  cv::Scalar mean, stddev;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::meanStdDev(grey, mean, stddev, mask);
  CHECK(stddev[0] > 10.0);
}

nlohmann::json json_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

}  // namespace

TEST_CASE("every task's object fills its colour mask, speckle texture included", "[sim][tasks][render]") {
  for (const char* name : sim::k_task_names) {
    TaskScene scene(name);
    check_object_fills_its_mask(scene, name);
  }
}

TEST_CASE("every new object fills its own colour mask in its task's scene", "[sim][tasks][render]") {
  for (const std::string& name : hudor::test::k_new_objects) {
    TaskScene scene(hudor::test::new_object(name), name);
    check_object_fills_its_mask(scene, name);
  }
}

TEST_CASE("a new object's task file is its task's file but for the object, and its scene holds that object", "[sim][tasks]") {
  for (const std::string& name : hudor::test::k_new_objects) {
    INFO(name);
    const sim::TaskDescription d = hudor::test::new_object(name);
    CHECK(name == d.task + "_" + d.variant);
    // Nothing but the object (and its name and prompt) differs from the task's own file: the
    // trained policy's settings are the task's.
    nlohmann::json variant = json_of(hudor::test::source_dir() / "tasks" / "new_objects" / (name + ".json"));
    nlohmann::json base = json_of(hudor::test::source_dir() / "tasks" / (d.task + ".json"));
    CHECK(variant["object"]["body"] == base["object"]["body"]);
    for (const char* key : {"variant", "variant_note", "text_prompt", "object"}) {
      variant.erase(key);
      base.erase(key);
    }
    CHECK(variant == base);
    TaskScene scene(d, name);
    const mjModel* m = scene.env.scene().model();
    const int geom = scene.env.scene().named_id(mjOBJ_GEOM, d.object_body);
    const Eigen::Vector3d half = *d.object_size_m / 2;
    const std::string shape = d.object_shape.value_or("box");
    CHECK(m->geom_type[geom] == (shape == "cylinder" ? mjGEOM_CYLINDER : (shape == "box" ? mjGEOM_BOX : mjGEOM_ELLIPSOID)));
    CHECK(m->geom_size[3 * geom] == Approx(half.x()));
    CHECK(m->geom_size[3 * geom + (shape == "cylinder" ? 1 : 2)] == Approx(half.z()));
    CHECK(m->body_mass[m->geom_bodyid[geom]] == Approx(*d.object_mass_kg));
    if (d.object_friction) {
      CHECK(m->geom_friction[3 * geom] == Approx(*d.object_friction));
      CHECK(m->geom_priority[geom] == 1);
    }
    // At rest where it starts: it neither sinks nor slides (1 s).
    const auto objects = scene.task->objects_at(d.area_centre_m);
    scene.env.reset({SimEnv::default_home_configuration(), objects});
    const Eigen::Vector3d start = scene.env.scene().body_pose(d.object_body).translation();
    for (int k = 0; k < 500; ++k) scene.env.physics_step();
    CHECK((scene.env.scene().body_pose(d.object_body).translation() - start).norm() < 1e-3);
    CHECK(start.z() == Approx(objects.back().H_OW.translation().z()).margin(1e-9));
  }
}

TEST_CASE("a new object is refused where the scene takes none, and with a wrong shape, size or name", "[sim][tasks]") {
  const auto dir = hudor::test::binary_dir() / "test_scratch" / "sim";
  std::filesystem::create_directories(dir);
  const auto refused = [&](const std::string& task, const std::function<void(nlohmann::json&)>& edit, const std::string& expected) {
    nlohmann::json j = json_of(hudor::test::source_dir() / "tasks" / (task + ".json"));
    edit(j);
    std::ofstream(dir / "new_object.json") << j.dump();
    CHECK_THROWS_WITH(sim::load_task_description(dir / "new_object.json"), Catch::Contains("new_object.json") && Catch::Contains(expected));
  };
  refused("paper_sliding", [](nlohmann::json& j) { j["object"]["mass_kg"] = 0.01; }, "field 'object.mass_kg': the paper_sliding scene takes no new object");
  refused("bread_picking", [](nlohmann::json& j) { j["object"]["shape"] = "sphere"; }, "field 'object.shape' = 'sphere'");
  refused("card_sliding", [](nlohmann::json& j) { j["object"]["shape"] = "cylinder"; }, "is not box (a card)");
  refused("bread_picking", [](nlohmann::json& j) {
    j["object"]["shape"] = "cylinder";
    j["object"]["size_m"] = {0.04, 0.05, 0.08};
  }, "a cylinder's x and y are its diameter");
  refused("card_sliding", [](nlohmann::json& j) { j["object"]["size_m"] = {0.08, 0.05, 0.0}; }, "field 'object.size_m' = 0");
  refused("card_sliding", [](nlohmann::json& j) { j["object"]["friction"] = -1; }, "field 'object.friction' = -1");
  refused("card_sliding", [](nlohmann::json& j) { j["variant"] = "Tea Bag"; }, "field 'variant' = 'Tea Bag'");
  // The task's own file has no new object: the scene's own object.
  const sim::TaskDescription own = description("card_sliding");
  CHECK(own.variant.empty());
  CHECK(!own.object_size_m);
  CHECK(!own.object_friction);
}

TEST_CASE("an object that falls off the card's box comes to rest on the table, and off the table on the floor", "[sim][tasks]") {
  TaskScene scene("card_sliding");
  auto objects = scene.task->objects_at({0.0, 0.0});
  REQUIRE(objects.size() == 2);
  objects[1].H_OW.translation() = Eigen::Vector3d(0.0, 0.3, 0.2);  // the card, beside the box
  scene.env.reset({SimEnv::default_home_configuration(), objects});
  for (int k = 0; k < 1000; ++k) scene.env.physics_step();  // 2 s
  const double z = scene.env.scene().body_pose("card").translation().z();
  CHECK(z > 0.0);
  CHECK(z < 0.01);
  objects[1].H_OW.translation() = Eigen::Vector3d(0.0, 1.0, 0.2);  // beyond the table's edge
  scene.env.reset({SimEnv::default_home_configuration(), objects});
  for (int k = 0; k < 1500; ++k) scene.env.physics_step();
  const double floor_z = scene.env.scene().body_pose("card").translation().z();
  CHECK(floor_z == Approx(-0.75).margin(0.01));
}

TEST_CASE("the card's box and the card start together over the area, the card on the box", "[sim][tasks]") {
  TaskScene scene("card_sliding");
  hudor::SplitMix64 rng(9);
  const auto objects = scene.task->sample_initial_objects(rng);
  REQUIRE(objects.size() == 2);
  CHECK(objects[0].name == "card_box");
  CHECK(objects[1].name == "card");
  CHECK((objects[0].H_OW.translation().head<2>() - objects[1].H_OW.translation().head<2>()).norm() < 1e-12);
  const auto surface = scene.task->support_surface(objects);
  CHECK(surface.kind == hudor::collision::Table::Kind::box);
  CHECK((surface.pose.translation() - objects[0].H_OW.translation()).norm() < 1e-12);
}

TEST_CASE("a stage counts only when every stage before it was reached, the last one is the success", "[sim][tasks]") {
  const auto task = sim::make_task(description("bread_picking"));
  // The bun touched, lifted 3 cm and dropped: reached and picked, not held.
  sim::TaskTrace trace;
  for (int k = 0; k <= 20; ++k) {
    sim::TaskState s;
    s.time_s = 0.2 * k;
    const double lift = k < 8 ? 0.0 : k < 14 ? 0.03 : 0.0;
    s.object_pose.translation() = Eigen::Vector3d(0, 0, 0.028 + lift);
    s.hand_contacts = k >= 5 && k < 14 ? 3 : 0;
    trace.push_back(s);
  }
  const sim::SuccessResult r = task->success(trace);
  REQUIRE(r.stages.size() == 3);
  CHECK(r.stages[0].name == "reached");
  CHECK(r.stages[0].reached);
  CHECK(r.stages[1].name == "picked");
  CHECK(r.stages[1].reached);
  CHECK(r.stages[2].name == "held");
  CHECK_FALSE(r.stages[2].reached);
  CHECK_FALSE(r.success);
  // Never touched: no stage counts, though the bun rose (say it was thrown).
  for (auto& s : trace) s.hand_contacts = 0;
  const sim::SuccessResult untouched = task->success(trace);
  CHECK_FALSE(untouched.stages[0].reached);
  CHECK_FALSE(untouched.stages[1].reached);
}
