// VLABench select_painting: "Please select the painting of style {style}". Three paintings
// hang on a board with a push button under each (fixed layout); the variant draws the style.
// Goal: the right button is pressed with a force in 0.01-100 N for more than 10 consecutive
// control steps. A press is the robot touching the cap with the cap pushed off its upper
// stop; the force is the cap's spring force, stiffness x (spring reference - position), as
// in assets/scenes/vlabench/select_painting.xml.
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

namespace {

constexpr double kStiffness = 300;    // N/m
constexpr double kSpringRef = 0.004;  // m above the upper stop
constexpr double kOffStop = 0.0005;   // m below the stop that counts as pushed
constexpr int kPressedSteps = 10;

class SelectPainting final : public VlaTask {
 public:
  using VlaTask::Instruction;
  using VlaTask::Plan;
  using VlaTask::Success;
  int Id() const override { return 7; }
  std::string Name() const override { return "select_painting"; }
  std::string SceneFile() const override { return "scenes/vlabench/select_painting.xml"; }
  int MaxSteps() const override { return 100; }
  std::vector<std::string> Targets() const override {
    return {"button_impressionism_cap", "button_cubism_cap", "button_pop_art_cap"};
  }
  std::string TargetName(int variant) const override {
    return std::vector<std::string>{"impressionism", "cubism", "pop art"}[variant];
  }
  std::string Instruction(int variant) const override {
    return "Please select the painting of style " + TargetName(variant);
  }
  std::vector<std::string> Objects() const override {
    return {"button_impressionism_cap", "button_cubism_cap", "button_pop_art_cap",
            "painting_impressionism",   "painting_cubism",   "painting_pop_art"};
  }
  std::vector<Placement> Placements() const override { return {}; }
  std::vector<std::string> ObservedJoints() const override {
    return {"button_impressionism_joint", "button_cubism_joint", "button_pop_art_joint"};
  }
  void Update(const SceneQuery& q, EpisodeState* s) const override {
    int& held = s->counters[0];
    held = Pressed(q, s->variant) ? held + 1 : 0;
  }
  bool Success(const SceneQuery& q, const EpisodeState& s) const override {
    (void)q;
    return s.counters[0] > kPressedSteps;
  }
  std::vector<Subgoal> Plan(int variant) const override {
    return {{Skill::kPress, Target(variant), Top(variant), Joint(variant)}};
  }

 private:
  std::string Base(int v) const { return Target(v).substr(0, Target(v).size() - 4); }
  std::string Top(int v) const { return Base(v) + "_top"; }
  std::string Joint(int v) const { return Base(v) + "_joint"; }
  bool Pressed(const SceneQuery& q, int v) const {
    const double pos = q.JointPos(Joint(v));
    const double force = kStiffness * (kSpringRef - pos);
    return pos < -kOffStop && force >= 0.01 && force <= 100 && q.InContact(Target(v), "link0");
  }
};

}  // namespace

std::unique_ptr<Task> MakeSelectPainting() { return std::make_unique<SelectPainting>(); }

}  // namespace fdb::sim::vlabench
