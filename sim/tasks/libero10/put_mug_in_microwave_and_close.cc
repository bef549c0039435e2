// LIBERO-10 task 9 (kitchen 6): put the yellow and white mug in the microwave and close it.
// The microwave stands with its front toward the robot (yaw -pi/2: its depth axis along +x,
// the door's hinge on the +y side, so the open door swings away from the mugs); its door
// starts open (q in [-2.094, -1.3]).
#include <cmath>

#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

// grasp point of the mugs' handle (assets/objects/libero/*_mug.xml: a box 0.024 deep at
// x = -0.054, from z = -0.025 to 0.035): 12 mm behind its centre, so that the pitched
// fingertips stop 9 mm short of the mug's wall, at a height where the pitched pads stay on it
constexpr std::array<double, 3> kMugHandle = {-0.066, 0.0, 0.005};

class PutMugInMicrowaveAndClose final : public Libero10Task {
 public:
  PutMugInMicrowaveAndClose()
      : Libero10Task({
            .id = 9,
            .name = "put_mug_in_microwave_and_close",
            .instruction = "put the yellow and white mug in the microwave and close it",
            .scene = "kitchen_6.xml",
            .objects = {"white_yellow_mug", "porcelain_mug"},
            .placements = {{"white_yellow_mug", {-.025, -.025, .025, .025}},
                           {"porcelain_mug", {-.125, -.275, -.075, -.225}}},
            .fixtures = {{"microwave", {-.01, .34, .01, .36}, -M_PI / 2}},
            // the mug by its handle, slid in through the front until the tool-centre point is
            // just inside the carcass (the wrist above stays clear of the roof), along the line
            // from the robot's base (28 degrees off the microwave's axis: the wrist then
            // pitches in the arm's plane, where joint 6 has room) and on the side away from the
            // hinge, clear of the door at its least open (74 degrees); its origin ends 3.5 cm in
            // front of the heating region's centre. Then the door swung shut by its outer face.
            .plan = {{.skill = Skill::kPickPlace,
                      .object = "white_yellow_mug",
                      .target = "microwave_heating",
                      .place_offset = {-0.035, 0.01, 0},
                      .grasp_offset = kMugHandle,
                      .yaw = 0.49,
                      .approach = Approach::kFront},
                     {.skill = Skill::kClose,
                      .target = "microwave_door_push",
                      .joint = "microwave_door_joint",
                      .joint_goal = -0.002,
                      .pivot = "microwave_hinge"}},
            .observed_sites = {"microwave_door_push", "microwave_hinge"},
            .observed_joints = {"microwave_door_joint"},
        }) {}
  void InitFixtures(const Scene& scene, mjData* d, core::Rng& rng) const override {
    SetJointUniform(scene, d, "microwave_door_joint", -2.094, -1.3, rng);  // open
  }
  bool Success(const SceneQuery& q) const override {
    return q.JointPos("microwave_door_joint") > -0.005 &&
           In(q, "white_yellow_mug", "microwave_heating");
  }
};

}  // namespace

std::unique_ptr<Task> MakePutMugInMicrowaveAndClose() {
  return std::make_unique<PutMugInMicrowaveAndClose>();
}

}  // namespace fdb::sim::libero10
