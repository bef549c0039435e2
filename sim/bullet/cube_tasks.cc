// The CUBE suite of the paper's real xArm setting (Table 3; ../shared/reference/xarm6_bullet.md):
// four 5 cm cubes (yellow, green, blue, red) and an open container on the table in front of
// the arm. Regions are relative to XArmTask::WorkspaceOrigin() (0.40 m in front of the base);
// the container stands on the left (+y), the cubes in a 2 x 2 grid of regions on the right.
#include "sim/bullet/xarm_env.h"
#include "sim/predicates.h"

namespace fdb::sim::bullet {

namespace {

constexpr double kCube = 0.025;  // half size
constexpr double kInner = 0.07, kWall = 0.005, kWallHalfHeight = 0.025, kFloor = 0.005;

BodySpec Cube(const std::string& color, std::array<float, 4> rgba) {
  return {.name = color + "_cube", .half_extents = Eigen::Vector3d::Constant(kCube), .mass = 0.05, .rgba = rgba};
}

// an open box: a floor and four walls, its origin at the floor's underside
BodySpec Container() {
  const double z = 2 * kFloor + kWallHalfHeight;
  const double outer = kInner + 2 * kWall;
  return {.name = "container",
          .parts = {{{0, 0, kFloor}, {outer, outer, kFloor}},
                    {{kInner + kWall, 0, z}, {kWall, outer, kWallHalfHeight}},
                    {{-kInner - kWall, 0, z}, {kWall, outer, kWallHalfHeight}},
                    {{0, kInner + kWall, z}, {kInner, kWall, kWallHalfHeight}},
                    {{0, -kInner - kWall, z}, {kInner, kWall, kWallHalfHeight}}},
          .mass = 0.3,
          .rgba = {0.55f, 0.42f, 0.3f, 1.f}};
}

struct CubeSpec {
  int id;
  std::string name, instruction;
  int max_steps;
  std::vector<Subgoal> plan;
  bool (*success)(const SceneQuery& q);
};

class CubeTask final : public XArmTask {
 public:
  explicit CubeTask(CubeSpec spec) : s_(std::move(spec)) {}
  std::string Suite() const override { return "cube"; }
  int Id() const override { return s_.id; }
  std::string Name() const override { return s_.name; }
  std::string Instruction() const override { return s_.instruction; }
  int MaxSteps() const override { return s_.max_steps; }
  std::vector<std::string> Objects() const override {
    return {"yellow_cube", "green_cube", "blue_cube", "red_cube", "container"};
  }
  std::vector<Placement> Placements() const override {
    return {{"container", {-0.05, 0.15, 0.05, 0.20}, 0.0, 0.0},
            {"yellow_cube", {-0.13, -0.22, -0.05, -0.13}, 0.0, kCube},
            {"green_cube", {0.02, -0.22, 0.10, -0.13}, 0.0, kCube},
            {"blue_cube", {-0.13, -0.07, -0.05, 0.01}, 0.0, kCube},
            {"red_cube", {0.02, -0.07, 0.10, 0.01}, 0.0, kCube}};
  }
  std::vector<BodySpec> Bodies() const override {
    return {Container(), Cube("yellow", {0.95f, 0.85f, 0.1f, 1.f}), Cube("green", {0.2f, 0.75f, 0.25f, 1.f}),
            Cube("blue", {0.15f, 0.3f, 0.9f, 1.f}), Cube("red", {0.9f, 0.15f, 0.12f, 1.f})};
  }
  std::vector<SiteSpec> Sites() const override {
    // the container's inside (floor top to rim) and the blue cube's top face
    return {{"container_inside", "container", {0, 0, 2 * kFloor + kWallHalfHeight}, {kInner - 0.005, kInner - 0.005, kWallHalfHeight}},
            {"blue_cube_top", "blue_cube", {0, 0, kCube + 0.005}, {0.02, 0.02, 0.005}}};
  }
  bool Success(const SceneQuery& q) const override { return s_.success(q); }
  std::vector<Subgoal> Plan() const override { return s_.plan; }

 private:
  CubeSpec s_;
};

}  // namespace

std::vector<std::unique_ptr<XArmTask>> CubeTasks() {
  std::vector<CubeSpec> specs = {
      {0, "yellow_cube_in_container", "Place the yellow cube into the container.", 300,
       {{Skill::kPickPlace, "yellow_cube", "container_inside"}},
       [](const SceneQuery& q) { return In(q, "yellow_cube", "container_inside"); }},
      {1, "green_cube_in_container", "Place the green cube into the container.", 300,
       {{Skill::kPickPlace, "green_cube", "container_inside"}},
       [](const SceneQuery& q) { return In(q, "green_cube", "container_inside"); }},
      // side by side along x, where the open fingers (closing along y) clear the walls
      {2, "blue_and_green_cubes_in_container", "Place both the blue cube and the green cube into the container.", 500,
       {{Skill::kPickPlace, "blue_cube", "container_inside", "", {-0.035, 0, 0}},
        {Skill::kPickPlace, "green_cube", "container_inside", "", {0.035, 0, 0}}},
       [](const SceneQuery& q) { return In(q, "blue_cube", "container_inside") && In(q, "green_cube", "container_inside"); }},
      {3, "red_cube_on_blue_cube", "Stack the red cube on top of the blue cube.", 300,
       {{Skill::kPickPlace, "red_cube", "blue_cube_top"}},
       [](const SceneQuery& q) { return OnObject(q, "red_cube", "blue_cube"); }},
  };
  std::vector<std::unique_ptr<XArmTask>> tasks;
  for (CubeSpec& s : specs) tasks.push_back(std::make_unique<CubeTask>(std::move(s)));
  return tasks;
}

}  // namespace fdb::sim::bullet
