// The failure tracker's onset rules on a scripted world (a FailureView whose bodies the test
// moves by hand), so every expected onset is known: a jittery hover after an approach is
// stuck from where progress ended, a jiggle at the end of an episode does not move the onset,
// an irreversible event comes first unless the hand idled long before it, a hand that idled
// long and then moved on without progress failed where it began to idle, and a success has
// no onset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "sim/failure.h"

namespace fdb::sim {
namespace {

// one plan object ("can", carried into the "basket" site), one other object ("box")
class OneCanTask final : public Task {
 public:
  std::string Suite() const override { return "test"; }
  int Id() const override { return 0; }
  std::string Name() const override { return "can_in_basket"; }
  std::string Instruction() const override { return "put the can in the basket"; }
  std::string SceneFile() const override { return "none.xml"; }
  int MaxSteps() const override { return 200; }
  std::vector<std::string> Objects() const override { return {"can", "box"}; }
  std::vector<Placement> Placements() const override {
    return {{"can", {0, 0, 0, 0}, 0, 0}, {"box", {0, 0, 0, 0}, 0, 0}};
  }
  bool Success(const SceneQuery&) const override { return false; }
  std::vector<Subgoal> Plan() const override {
    Subgoal g;
    g.skill = Skill::kPickPlace;
    g.object = "can";
    g.target = "basket";
    return {g};
  }
};

// bodies: 0 world, 1 can, 2 box, 3 hand; site 0 basket (a 10 cm cube's region at x = 1)
class ScriptedWorld final : public FailureView {
 public:
  Eigen::Vector3d can = Eigen::Vector3d::Zero(), box{0.0, -0.5, 0.0}, hand{0.5, 0.0, 0.0};
  std::vector<Contact> contacts;

  const Task& task() const override { return task_; }
  int NumBodies() const override { return 4; }
  int FindBody(const std::string& name) const override {
    for (int b = 0; b < 4; ++b)
      if (BodyName(b) == name) return b;
    return -1;
  }
  std::string BodyName(int body) const override { return std::vector<std::string>{"world", "can", "box", "hand"}[size_t(body)]; }
  bool IsRobot(int body) const override { return body == 3; }
  bool IsHand(int body) const override { return body == 3; }
  bool IsMovable(int body) const override { return body == 1 || body == 2; }
  int FindSite(const std::string& name) const override { return name == "basket" ? 0 : -1; }
  Eigen::Vector3d SitePos(int) const override { return {1.0, 0.0, 0.0}; }
  int FindJoint(const std::string&) const override { return -1; }
  Eigen::Vector3d BodyPos(int body) const override {
    return body == 1 ? can : body == 2 ? box : body == 3 ? hand : Eigen::Vector3d::Zero();
  }
  Eigen::Quaterniond BodyQuat(int) const override { return Eigen::Quaterniond::Identity(); }
  double JointPos(int) const override { return 0; }
  Eigen::Vector3d HandPos() const override { return hand; }
  bool InSite(const Eigen::Vector3d& p, int site, double margin) const override {
    return InSiteRegion(p - SitePos(site), {0.05, 0.05, 0.05}, margin);
  }
  void RobotContacts(std::vector<Contact>* out) const override { *out = contacts; }

 private:
  OneCanTask task_;
};

// runs `steps` control steps, `move(world, step)` setting the state after each
std::optional<FailureEvent> Track(int steps, const std::function<void(ScriptedWorld&, int)>& move, bool success = false) {
  ScriptedWorld w;
  FailureTracker t(w, w.task().Plan());
  t.Start(w);
  for (int k = 0; k < steps; ++k) {
    move(w, k);
    t.Update(w, k);
  }
  return t.Onset(success, steps);
}

TEST(FailureOnset, AJitteryHoverAfterAnApproachIsStuckFromWhereTheHoverBegan) {
  // 2 cm a step toward the can for 20 steps, then a hover over it with a 6 cm jitter: the
  // older 2 cm stillness never held, so it said "other at step 0" (the can never moved); the
  // hand is within 8 cm of where it ends from step 16 on
  const auto onset = Track(200, [](ScriptedWorld& w, int k) {
    if (k < 20) w.hand = {0.5 - 0.02 * (k + 1), 0.0, 0.0};
    else w.hand = {0.1, k % 2 ? 0.03 : -0.03, 0.0};
  });
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->type, core::FailureType::kStuck);
  EXPECT_EQ(onset->step, 16);
}

TEST(FailureOnset, ProgressDuringTheHoverMovesItsStart) {
  // the same hover, but the can slides 1.1 cm a step toward the basket from step 20 to 60
  // (each step beats its best distance by more than 1 cm): stuck from step 60, the last
  // progress, not from the hover's start
  const auto onset = Track(200, [](ScriptedWorld& w, int k) {
    if (k < 20) w.hand = {0.5 - 0.02 * (k + 1), 0.0, 0.0};
    else w.hand = {0.1, k % 2 ? 0.03 : -0.03, 0.0};
    if (k >= 20 && k <= 60) w.can.x() = 0.011 * (k - 19);
  });
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->type, core::FailureType::kStuck);
  EXPECT_EQ(onset->step, 60);
}

TEST(FailureOnset, AJiggleAtTheEndDoesNotMoveTheOnsetFromTheLastProgress) {
  // the can carried 1.5 cm a step toward the basket to step 49, then the hand circles away and
  // the can is nudged back and forth by 1.5 cm over the last 10 steps (the older rule, the
  // last motion of a plan object, said step 199)
  const auto onset = Track(200, [](ScriptedWorld& w, int k) {
    if (k < 50) {
      w.can = {0.015 * (k + 1), 0.0, 0.0};
      w.hand = w.can;
    } else {
      const double a = 0.1 * (k - 50);
      w.hand = {0.75 + 0.2 * std::cos(a), 0.3 + 0.2 * std::sin(a), 0.2};
      if (k >= 190) w.can.x() = k % 2 ? 0.75 : 0.735;
    }
  });
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->type, core::FailureType::kOther);
  EXPECT_EQ(onset->step, 49);
}

TEST(FailureOnset, WithoutAnyProgressAWanderingHandFailsAtTheStart) {
  // the hand goes away from the can and keeps circling: no measure ever beats its start
  const auto onset = Track(120, [](ScriptedWorld& w, int k) {
    const double a = 0.1 * k;
    w.hand = {0.8 + 0.2 * std::cos(a), 0.4 + 0.2 * std::sin(a), 0.3};
  });
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->type, core::FailureType::kOther);
  EXPECT_EQ(onset->step, 0);
}

TEST(FailureOnset, AnIrreversibleEventComesFirstAndASuccessHasNoOnset) {
  auto move = [](ScriptedWorld& w, int k) {
    if (k < 20) w.hand = {0.5 - 0.02 * (k + 1), 0.0, 0.0};
    w.contacts.clear();
    if (k == 30) w.contacts.push_back({3, 2, 120.0});  // the hand presses the box with 120 N
  };
  const auto onset = Track(200, move);
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->type, core::FailureType::kCollision);
  EXPECT_EQ(onset->step, 30);
  EXPECT_EQ(onset->detail, "box");
  EXPECT_FALSE(Track(200, move, /*success=*/true).has_value());
}

// The can held 10 cm up by a hand touching it, carried 1.5 cm a step toward the basket over
// steps 0-29 and held still after, and let go at step `release` (a drop: in the air, away from
// the basket). `resume` (if >= 0): the carrying goes on for 20 steps from there.
void CarryHoldAndDrop(ScriptedWorld& w, int k, int release, int resume = -1) {
  const int carried = std::min(k + 1, 30) + (resume >= 0 && k >= resume ? std::min(k - resume + 1, 20) : 0);
  w.can = {0.015 * carried, 0.0, 0.1};
  w.contacts.clear();
  if (k < release) {
    w.hand = w.can;
    w.contacts.push_back({3, 1, 5.0});
  } else {
    w.hand = {0.2, 0.4, 0.3};
  }
}

TEST(FailureOnset, AnIdleHandBeforeAnEventIsWhereTheFailureBegan) {
  // carried to step 29 (the last progress), held still over steps 30-149, dropped at 150: the
  // drop is an event, but the failure began where the carrying stopped (on LIBERO-10's stove
  // task: the pot set down, the knob never turned, the pot knocked off 300 steps later)
  ScriptedWorld w;
  FailureTracker t(w, w.task().Plan());
  t.Start(w);
  for (int k = 0; k < 200; ++k) {
    CarryHoldAndDrop(w, k, 150);
    t.Update(w, k);
  }
  ASSERT_TRUE(t.First().has_value());
  EXPECT_EQ(t.First()->type, core::FailureType::kDrop);
  EXPECT_EQ(t.First()->step, 150);
  const auto onset = t.Onset(false, 200);
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->type, core::FailureType::kStuck);
  EXPECT_EQ(onset->step, 29);
  EXPECT_EQ(onset->detail, "the hand idled without progress before can");
  // idle for 99 steps only (29-127, dropped at 128): a pause, and the drop is the onset; one
  // step more and the idling is
  for (const int release : {128, 129}) {
    const auto hold = Track(200, [release](ScriptedWorld& s, int k) { CarryHoldAndDrop(s, k, release); });
    ASSERT_TRUE(hold.has_value());
    EXPECT_EQ(hold->type, release == 128 ? core::FailureType::kDrop : core::FailureType::kStuck) << release;
    EXPECT_EQ(hold->step, release == 128 ? 128 : 29) << release;
  }
}

TEST(FailureOnset, AnIdleStretchThatProgressFollowsWasAPause) {
  // idle over steps 30-149, carried on from 150 to 169, dropped at 250 (80 steps after the
  // carrying stopped again): the idling before the last progress is no failure, and the drop
  // is the onset
  const auto onset = Track(300, [](ScriptedWorld& w, int k) { CarryHoldAndDrop(w, k, 250, 150); });
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(onset->type, core::FailureType::kDrop);
  EXPECT_EQ(onset->step, 250);
}

TEST(FailureOnset, WithoutAnEventAnIdleHandThatMovedOnLaterFailedWhereItBeganToIdle) {
  // the can pushed along the table to step 29 (the last progress), the hand still at it up to
  // step `leave`, then away to hover elsewhere for the last 71-72 steps, no event: 100 idle
  // steps (29-128) are where the failure began (pi0-bc beside the book, then over the caddy);
  // 99 are a pause, and the final hover is the onset
  for (const int leave : {128, 129}) {
    const auto onset = Track(200, [leave](ScriptedWorld& w, int k) {
      w.can = {0.015 * std::min(k + 1, 30), 0.0, 0.0};
      w.hand = k < leave ? w.can : Eigen::Vector3d{0.2, 0.4, 0.3};
    });
    ASSERT_TRUE(onset.has_value()) << leave;
    EXPECT_EQ(onset->type, core::FailureType::kStuck) << leave;
    EXPECT_EQ(onset->step, leave == 128 ? 128 : 29) << leave;
    EXPECT_EQ(onset->detail, leave == 128 ? "the hand hovered where it ended, without progress"
                                          : "the hand idled without progress, and made none after")
        << leave;
  }
}

}  // namespace
}  // namespace fdb::sim
