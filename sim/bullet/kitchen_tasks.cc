// The KITCHEN suite of the paper's real xArm setting (Table 3; ../shared/reference/xarm6_bullet.md):
// a duck doll, a carrot, a bowl and a plate on the table in front of the arm, each a compound
// of boxes. Regions are relative to XArmTask::WorkspaceOrigin() (0.40 m in front of the base):
// the bowl on the left (+y), the duck and the carrot on the right, the plate at the front.
//
// Sizes are chosen for the xArm gripper (84 mm stroke): the duck's body (44 mm) and the carrot
// (32 mm) are grasped across y from above; the bowl (16 cm inside, so that the open fingers
// clear its walls beside what is already in it) is grasped by its +y wall, whose 10 mm the
// fingers close across.
#include <cmath>

#include "sim/bullet/spec_task.h"
#include "sim/predicates.h"

namespace fdb::sim::bullet {

namespace {

constexpr double kBowlInner = 0.08, kBowlWall = 0.005, kBowlWallHalf = 0.025, kBowlFloor = 0.004;
constexpr double kBowlHalfHeight = kBowlFloor + kBowlWallHalf;  // its origin is at mid-height
constexpr double kPlateHalf = 0.085, kPlateHalfThick = 0.006;
constexpr double kDuckHalfHeight = 0.02, kCarrotHalf = 0.016;
// the pads reach 20 mm below the tool centre: grasps at least 26 mm above the table keep them
// off it (a pad pressed on the table cannot close)
constexpr std::array<double, 3> kDuckGrasp = {0, 0, 0.006}, kCarrotGrasp = {0, 0, 0.01};

BodySpec Duck() {
  const std::array<float, 4> yellow = {0.98f, 0.82f, 0.12f, 1.f};
  return {.name = "duck",
          .parts = {{{0, 0, 0}, {0.03, 0.022, kDuckHalfHeight}, yellow},
                    {{0.018, 0, 0.032}, {0.014, 0.014, 0.014}, yellow},
                    {{0.038, 0, 0.030}, {0.008, 0.006, 0.004}, {0.95f, 0.45f, 0.1f, 1.f}}},
          .mass = 0.04,
          .rgba = yellow};
}

BodySpec Carrot() {
  return {.name = "carrot",
          .parts = {{{0, 0, 0}, {0.04, kCarrotHalf, kCarrotHalf}, {0.95f, 0.5f, 0.08f, 1.f}},
                    {{-0.05, 0, 0}, {0.012, 0.008, 0.008}, {0.2f, 0.65f, 0.2f, 1.f}}},
          .mass = 0.03,
          .rgba = {0.95f, 0.5f, 0.08f, 1.f}};
}

BodySpec Plate() {
  return {.name = "plate",
          .half_extents = {kPlateHalf, kPlateHalf, kPlateHalfThick},
          .mass = 0.4,
          .rgba = {0.93f, 0.93f, 0.9f, 1.f}};
}

// the suite's one scene; a task adds its plan and predicate
XArmTaskSpec Scene(int id, std::string name, std::string instruction, int max_steps) {
  XArmTaskSpec s = NamedSpec("kitchen", id, std::move(name), std::move(instruction), max_steps);
  s.objects = {"duck", "carrot", "bowl", "plate"};
  s.placements = {{"bowl", {-0.06, 0.18, 0.0, 0.22}, 0.0, kBowlHalfHeight},
                  {"plate", {0.16, -0.02, 0.20, 0.02}, 0.0, kPlateHalfThick},
                  {"duck", {-0.12, -0.22, -0.04, -0.14}, 0.0, kDuckHalfHeight},
                  {"carrot", {0.0, -0.22, 0.08, -0.14}, 0.0, kCarrotHalf}};
  s.bodies = {OpenBox("bowl", kBowlInner, kBowlWall, kBowlWallHalf, kBowlFloor, 0.15, {0.45f, 0.7f, 0.9f, 1.f}, false),
              Plate(), Duck(), Carrot()};
  // the bowl's inside (floor top to rim) and the plate's top face
  s.sites = {{"bowl_inside", "bowl", {0, 0, kBowlFloor}, {kBowlInner - 0.005, kBowlInner - 0.005, kBowlWallHalf}},
             {"plate_top", "plate", {0, 0, kPlateHalfThick + 0.005}, {kPlateHalf - 0.02, kPlateHalf - 0.02, 0.005}}};
  return s;
}

}  // namespace

std::vector<std::unique_ptr<XArmTask>> KitchenTasks() {
  std::vector<XArmTaskSpec> specs;
  XArmTaskSpec s = Scene(0, "duck_in_bowl", "Place the duck doll in the bowl.", 300);
  s.plan = {{Skill::kPickPlace, "duck", "bowl_inside", "", {0, 0, 0}, kDuckGrasp}};
  s.success = [](const SceneQuery& q) { return In(q, "duck", "bowl_inside"); };
  specs.push_back(s);
  s = Scene(1, "carrot_in_bowl", "Place the carrot in the bowl.", 300);
  s.plan = {{Skill::kPickPlace, "carrot", "bowl_inside", "", {0, 0, 0}, kCarrotGrasp}};
  s.success = [](const SceneQuery& q) { return In(q, "carrot", "bowl_inside"); };
  specs.push_back(s);
  // side by side across y, both lying along x, the open fingers clear of the walls
  s = Scene(2, "carrot_and_duck_in_bowl", "Place both the carrot and the duck in the bowl.", 500);
  s.plan = {{Skill::kPickPlace, "carrot", "bowl_inside", "", {0, -0.03, 0}, kCarrotGrasp},
            {Skill::kPickPlace, "duck", "bowl_inside", "", {0, 0.03, 0}, kDuckGrasp}};
  s.success = [](const SceneQuery& q) { return In(q, "carrot", "bowl_inside") && In(q, "duck", "bowl_inside"); };
  specs.push_back(s);
  // the bowl carried by its +y wall, 15 mm below the rim
  s = Scene(3, "carrot_in_bowl_then_bowl_on_plate", "Place the carrot in the bowl, then place the bowl on the plate.",
            500);
  s.plan = {{Skill::kPickPlace, "carrot", "bowl_inside", "", {0, 0, 0}, kCarrotGrasp},
            {Skill::kPickPlace, "bowl", "plate_top", "", {0, 0, 0}, {0, kBowlInner + kBowlWall, 0.015}}};
  s.success = [](const SceneQuery& q) { return In(q, "carrot", "bowl_inside") && OnObject(q, "bowl", "plate"); };
  specs.push_back(s);
  std::vector<std::unique_ptr<XArmTask>> tasks;
  for (XArmTaskSpec& spec : specs) tasks.push_back(std::make_unique<SpecTask>(std::move(spec)));
  return tasks;
}

}  // namespace fdb::sim::bullet
