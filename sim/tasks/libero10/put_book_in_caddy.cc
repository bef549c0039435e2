// LIBERO-10 task 5 (study 1): pick up the book and place it in the back compartment of the
// caddy. The caddy stands with yaw pi, so its back compartment faces the robot.
#include <cmath>

#include "sim/predicates.h"
#include "sim/tasks/libero10/libero10_task.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

namespace {

class PutBookInCaddy final : public Libero10Task {
 public:
  PutBookInCaddy()
      : Libero10Task({
            .id = 5,
            .name = "put_book_in_caddy",
            .instruction = "pick up the book and place it in the back compartment of the caddy",
            .scene = "study_1.xml",
            .objects = {"black_book", "white_yellow_mug"},
            .placements = {{"black_book", {-.025, .125, .025, .175}},
                           {"white_yellow_mug", {.075, -.025, .125, .025}}},
            .fixtures = {{"desk_caddy", {-.21, -.15, -.19, -.13}, M_PI}},
            // the book stands with its thickness along x: fingers close along x (yaw pi/2),
            // grasped high so it clears the caddy's walls
            .plan = {{Skill::kPickPlace, "black_book", "desk_caddy_back_contain", "", {0, 0, 0},
                      {0, 0, 0.035}, M_PI / 2}},
        }) {}
  bool Success(const SceneQuery& q) const override {
    return In(q, "black_book", "desk_caddy_back_contain");
  }
};

}  // namespace

std::unique_ptr<Task> MakePutBookInCaddy() { return std::make_unique<PutBookInCaddy>(); }

}  // namespace fdb::sim::libero10
