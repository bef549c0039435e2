// The CUBE suite of the paper's real xArm setting (Table 3; ../shared/reference/xarm6_bullet.md):
// four 5 cm cubes (yellow, green, blue, red) and an open container on the table in front of
// the arm. Regions are relative to XArmTask::WorkspaceOrigin() (0.40 m in front of the base);
// the container stands on the left (+y), the cubes in a 2 x 2 grid of regions on the right.
#include "sim/bullet/spec_task.h"
#include "sim/predicates.h"

namespace fdb::sim::bullet {

namespace {

constexpr double kCube = 0.025;  // half size
constexpr double kInner = 0.07, kWall = 0.005, kWallHalfHeight = 0.025, kFloor = 0.005;

BodySpec Cube(const std::string& color, std::array<float, 4> rgba) {
  return {.name = color + "_cube", .half_extents = Eigen::Vector3d::Constant(kCube), .mass = 0.05, .rgba = rgba};
}

// the suite's one scene; a task adds its plan and predicate
XArmTaskSpec Scene(int id, std::string name, std::string instruction, int max_steps) {
  XArmTaskSpec s = NamedSpec("cube", id, std::move(name), std::move(instruction), max_steps);
  s.objects = {"yellow_cube", "green_cube", "blue_cube", "red_cube", "container"};
  s.placements = {{"container", {-0.05, 0.15, 0.05, 0.20}, 0.0, 0.0},
                  {"yellow_cube", {-0.13, -0.22, -0.05, -0.13}, 0.0, kCube},
                  {"green_cube", {0.02, -0.22, 0.10, -0.13}, 0.0, kCube},
                  {"blue_cube", {-0.13, -0.07, -0.05, 0.01}, 0.0, kCube},
                  {"red_cube", {0.02, -0.07, 0.10, 0.01}, 0.0, kCube}};
  s.bodies = {OpenBox("container", kInner, kWall, kWallHalfHeight, kFloor, 0.3, {0.55f, 0.42f, 0.3f, 1.f}, true),
              Cube("yellow", {0.95f, 0.85f, 0.1f, 1.f}), Cube("green", {0.2f, 0.75f, 0.25f, 1.f}),
              Cube("blue", {0.15f, 0.3f, 0.9f, 1.f}), Cube("red", {0.9f, 0.15f, 0.12f, 1.f})};
  // the container's inside (floor top to rim) and the blue cube's top face
  s.sites = {{"container_inside", "container", {0, 0, 2 * kFloor + kWallHalfHeight},
              {kInner - 0.005, kInner - 0.005, kWallHalfHeight}},
             {"blue_cube_top", "blue_cube", {0, 0, kCube + 0.005}, {0.02, 0.02, 0.005}}};
  return s;
}

}  // namespace

std::vector<XArmTaskSpec> CubeSpecs() {
  std::vector<XArmTaskSpec> specs;
  XArmTaskSpec s = Scene(0, "yellow_cube_in_container", "Place the yellow cube into the container.", 300);
  s.plan = {{Skill::kPickPlace, "yellow_cube", "container_inside"}};
  s.success = [](const SceneQuery& q) { return In(q, "yellow_cube", "container_inside"); };
  specs.push_back(s);
  s = Scene(1, "green_cube_in_container", "Place the green cube into the container.", 300);
  s.plan = {{Skill::kPickPlace, "green_cube", "container_inside"}};
  s.success = [](const SceneQuery& q) { return In(q, "green_cube", "container_inside"); };
  specs.push_back(s);
  // side by side along x, where the open fingers (closing along y) clear the walls
  s = Scene(2, "blue_and_green_cubes_in_container", "Place both the blue cube and the green cube into the container.",
            500);
  s.plan = {{Skill::kPickPlace, "blue_cube", "container_inside", "", {-0.035, 0, 0}},
            {Skill::kPickPlace, "green_cube", "container_inside", "", {0.035, 0, 0}}};
  s.success = [](const SceneQuery& q) {
    return In(q, "blue_cube", "container_inside") && In(q, "green_cube", "container_inside");
  };
  specs.push_back(s);
  s = Scene(3, "red_cube_on_blue_cube", "Stack the red cube on top of the blue cube.", 300);
  s.plan = {{Skill::kPickPlace, "red_cube", "blue_cube_top"}};
  s.plan[0].settle = 10;
  s.success = [](const SceneQuery& q) { return OnObject(q, "red_cube", "blue_cube"); };
  specs.push_back(s);
  return specs;
}

std::vector<std::unique_ptr<XArmTask>> CubeTasks() {
  std::vector<std::unique_ptr<XArmTask>> tasks;
  for (XArmTaskSpec& spec : CubeSpecs()) tasks.push_back(std::make_unique<SpecTask>(std::move(spec)));
  return tasks;
}

std::vector<std::unique_ptr<Task>> CubeMujocoTasks() {
  std::vector<std::unique_ptr<Task>> tasks;
  for (XArmTaskSpec& spec : CubeSpecs()) {
    spec.suite = "cube-mujoco";
    tasks.push_back(std::make_unique<MjSpecTask>(std::move(spec)));
  }
  return tasks;
}

BodySpec OpenBox(const std::string& name, double inner, double wall, double wall_half_height, double floor,
                 double mass, std::array<float, 4> rgba, bool origin_at_bottom) {
  const double base = origin_at_bottom ? 0.0 : -(floor + wall_half_height);  // the floor's underside
  const double z = base + 2 * floor + wall_half_height;
  const double outer = inner + 2 * wall;
  return {.name = name,
          .parts = {{{0, 0, base + floor}, {outer, outer, floor}},
                    {{inner + wall, 0, z}, {wall, outer, wall_half_height}},
                    {{-inner - wall, 0, z}, {wall, outer, wall_half_height}},
                    {{0, inner + wall, z}, {inner, wall, wall_half_height}},
                    {{0, -inner - wall, z}, {inner, wall, wall_half_height}}},
          .mass = mass,
          .rgba = rgba};
}

}  // namespace fdb::sim::bullet
