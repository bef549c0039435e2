// The CUBE and KITCHEN suites on the xArm (issue 17): initial states in their regions with the
// goal false, the scripted expert (written once, for the Panda's suites) solving every task
// through the same sim::Observation, and episodes that repeat bit for bit.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <string>

#include "policies/scripted.h"
#include "sim/bullet/xarm_env.h"

namespace fdb::sim::bullet {
namespace {

std::vector<std::unique_ptr<XArmTask>> Suite(const std::string& name) {
  return name == "cube" ? CubeTasks() : KitchenTasks();
}

class XArmSuite : public testing::TestWithParam<std::string> {};

TEST_P(XArmSuite, InitialStatesLieInTheirRegionsWithTheGoalFalse) {
  const auto tasks = Suite(GetParam());
  ASSERT_EQ(tasks.size(), 4u);
  for (const auto& t : tasks) {
    XArmEnv env(*t);
    for (uint64_t seed = 0; seed < 4; ++seed) {
      env.Reset(seed);
      EXPECT_FALSE(env.Success()) << t->Name() << " seed " << seed;
      EXPECT_EQ(env.world().Problem(), "");
      const Eigen::Vector2d o = t->WorkspaceOrigin();
      for (const Placement& p : t->Placements()) {
        const Eigen::Vector3d pos = env.world().BodyPose(env.world().FindBody(p.body)).pos;
        EXPECT_GE(pos.x(), o.x() + p.region.xmin - 0.005) << p.body;
        EXPECT_LE(pos.x(), o.x() + p.region.xmax + 0.005) << p.body;
        EXPECT_GE(pos.y(), o.y() + p.region.ymin - 0.005) << p.body;
        EXPECT_LE(pos.y(), o.y() + p.region.ymax + 0.005) << p.body;
        EXPECT_NEAR(pos.z(), p.half_height, 0.003) << p.body << " rests on the table";
      }
    }
  }
}

// what the expert saw and did at one step
using StepObserver = std::function<void(const Observation&, const sim::Action&)>;

// runs the scripted expert on one episode; returns whether the goal held for 0.5 s after it was
// first reached
bool ExpertEpisode(const XArmTask& task, uint64_t seed, std::vector<double>* trace = nullptr,
                   const StepObserver& observe = nullptr) {
  XArmEnv env(task);
  env.Reset(seed);
  policies::PolicyConfig pc;
  policies::ScriptedPolicy expert(pc);
  expert.Reset(task, seed);
  int held = 0;
  while (!env.Done()) {
    const Observation obs = env.Observe();
    const sim::Action a = expert.Act(obs).action;
    if (observe) observe(obs, a);
    env.Step(a);
    if (trace) {
      const std::vector<double> s = env.world().StateVector();
      trace->insert(trace->end(), s.begin(), s.end());
    }
    EXPECT_EQ(env.world().Problem(), "") << task.Name() << " seed " << seed << " step " << env.step();
    held = env.Success() ? held + 1 : 0;
    if (held >= 10) return true;  // 0.5 s at 20 Hz
  }
  return false;
}

// What the process writes to stdout and stderr (file descriptors 1 and 2) while it lives:
// Bullet reports its warnings with printf, which no hook of Debian's build intercepts.
class CapturedOutput {
 public:
  CapturedOutput() : file_(std::tmpfile()) {
    std::fflush(stdout), std::fflush(stderr);
    saved_[0] = ::dup(1), saved_[1] = ::dup(2);
    ::dup2(::fileno(file_), 1), ::dup2(::fileno(file_), 2);
  }
  ~CapturedOutput() { Release(); }
  // restores the descriptors and returns what was written meanwhile
  std::string Release() {
    if (saved_[0] < 0) return text_;
    std::fflush(stdout), std::fflush(stderr);
    ::dup2(saved_[0], 1), ::dup2(saved_[1], 2);
    ::close(saved_[0]), ::close(saved_[1]);
    saved_[0] = saved_[1] = -1;
    std::rewind(file_);
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof(buf), file_)) > 0;) text_.append(buf, n);
    std::fclose(file_);
    return text_;
  }

 private:
  std::FILE* file_;
  int saved_[2] = {-1, -1};
  std::string text_;
};

TEST_P(XArmSuite, TheScriptedExpertSolvesEveryTaskWithoutABulletWarning) {
  for (const auto& t : Suite(GetParam())) {
    int solved = 0;
    const int n = 4;
    CapturedOutput output;
    for (uint64_t seed = 0; seed < uint64_t(n); ++seed) solved += ExpertEpisode(*t, seed);
    EXPECT_EQ(output.Release(), "") << t->Name() << ": Bullet (or a failed check) printed this";
    EXPECT_GE(solved, n - 1) << t->Name() << ": " << solved << " of " << n;
  }
}

// The stack (red on blue) is let go only once the tool is still: released while the xArm
// still sprang back from its descent, the red cube landed off-centre and tipped (37 of 50 seeds
// before Subgoal::settle). Over ten seeds every stack holds, and at the step the fingers are
// told to open the tool has moved less than 2 mm (0.04 m/s) since the step before.
TEST(XArmStack, TheExpertLetsGoOfTheRedCubeOnlyWhenTheToolIsStill) {
  const auto tasks = CubeTasks();
  const XArmTask& stack = *tasks[3];
  ASSERT_EQ(stack.Name(), "red_cube_on_blue_cube");
  ASSERT_GT(stack.Plan().at(0).settle, 0);
  for (uint64_t seed = 0; seed < 10; ++seed) {
    std::optional<Eigen::Vector3d> last;
    int closed_steps = 0;
    double moved_at_open = -1;  // the tool's travel over the step before the first opening
    const auto observe = [&](const Observation& obs, const sim::Action& a) {
      const double moved = last ? (obs.ee_pos - *last).norm() : 0.0;
      last = obs.ee_pos;
      if (a[6] > 0) ++closed_steps;
      else if (closed_steps > 0 && moved_at_open < 0) moved_at_open = moved;
    };
    EXPECT_TRUE(ExpertEpisode(stack, seed, nullptr, observe)) << "seed " << seed;
    ASSERT_GE(moved_at_open, 0) << "seed " << seed << ": the fingers never opened after the grasp";
    EXPECT_LT(moved_at_open, 0.002) << "seed " << seed;
  }
}

TEST(CapturedOutput, CatchesWhatPrintfWrites) {  // the check above can fail
  CapturedOutput output;
  std::printf("btMultiBody: a warning\n");
  std::fprintf(stderr, "and an error\n");
  const std::string text = output.Release();  // in either order: stdout is buffered, stderr not
  EXPECT_NE(text.find("btMultiBody: a warning\n"), std::string::npos) << text;
  EXPECT_NE(text.find("and an error\n"), std::string::npos) << text;
  EXPECT_EQ(text.size(), 36u) << text;
}

TEST_P(XArmSuite, AnEpisodeRepeatsBitForBit) {
  const auto tasks = Suite(GetParam());
  std::vector<double> a, b;
  ExpertEpisode(*tasks[3], 5, &a);
  ExpertEpisode(*tasks[3], 5, &b);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

INSTANTIATE_TEST_SUITE_P(Suites, XArmSuite, testing::Values("cube", "kitchen"));

}  // namespace
}  // namespace fdb::sim::bullet
