// An xArm task written as data (the CUBE and KITCHEN suites): the scene's bodies and sites, the
// placements, the plan in the skills' vocabulary and the success predicate.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "sim/bullet/xarm_env.h"

namespace fdb::sim::bullet {

struct XArmTaskSpec {
  std::string suite;
  int id = 0;
  std::string name, instruction;
  int max_steps = 300;
  std::vector<std::string> objects;  // what a policy perceives, in order
  std::vector<Placement> placements;
  std::vector<BodySpec> bodies;
  std::vector<SiteSpec> sites;
  std::vector<Subgoal> plan;
  std::function<bool(const SceneQuery&)> success;
};

// a spec with its names and step cap; the suite's scene and the task's plan come after
inline XArmTaskSpec NamedSpec(std::string suite, int id, std::string name, std::string instruction, int max_steps) {
  XArmTaskSpec s;
  s.suite = std::move(suite);
  s.id = id;
  s.name = std::move(name);
  s.instruction = std::move(instruction);
  s.max_steps = max_steps;
  return s;
}

// A task answered from its spec, on either engine's task interface (Base: XArmTask for Bullet,
// Task for MuJoCo): everything but the scene.
template <class Base>
class SpecTaskOf : public Base {
 public:
  explicit SpecTaskOf(XArmTaskSpec spec) : s_(std::move(spec)) {}
  std::string Suite() const override { return s_.suite; }
  int Id() const override { return s_.id; }
  std::string Name() const override { return s_.name; }
  std::string Instruction() const override { return s_.instruction; }
  int MaxSteps() const override { return s_.max_steps; }
  std::vector<std::string> Objects() const override { return s_.objects; }
  std::vector<Placement> Placements() const override { return s_.placements; }
  bool Success(const SceneQuery& q) const override { return s_.success(q); }
  std::vector<Subgoal> Plan() const override { return s_.plan; }

 protected:
  XArmTaskSpec s_;
};

// On Bullet: the world is built from the spec's bodies and sites.
class SpecTask final : public SpecTaskOf<XArmTask> {
 public:
  using SpecTaskOf::SpecTaskOf;
  std::vector<BodySpec> Bodies() const override { return s_.bodies; }
  std::vector<SiteSpec> Sites() const override { return s_.sites; }
};

// The same task on the MuJoCo engine (the engine shift of issue 17): the Panda standing where
// the xArm stands, on the xArm's tabletop drawn again in MJCF (assets/rooms/xarm_tabletop.xml),
// the spec's bodies as free bodies of box geoms (mass shared by volume, its friction and colours)
// and its sites as box sites, in the same world coordinates; placements, plan and predicate
// are the spec's own. Suite() is the spec's suite.
class MjSpecTask final : public SpecTaskOf<Task> {
 public:
  explicit MjSpecTask(XArmTaskSpec spec);
  std::string SceneFile() const override { return s_.suite + "/" + s_.name + " (generated MJCF)"; }
  std::string SceneXml() const override { return xml_; }

 private:
  std::string xml_;
};

// The MJCF of a spec's scene for MjSpecTask (exposed for tests).
std::string SpecMjcf(const XArmTaskSpec& spec);

// The CUBE suite's specs (suite "cube"); CubeTasks() builds them on Bullet.
std::vector<XArmTaskSpec> CubeSpecs();
// The CUBE suite on MuJoCo: suite "cube-mujoco", the same four tasks and ids.
std::vector<std::unique_ptr<Task>> CubeMujocoTasks();

// an open box of inner half size `inner`: a floor and four walls, named `name`; its origin at
// the floor's underside (origin_at_bottom) or at the middle of its height
BodySpec OpenBox(const std::string& name, double inner, double wall, double wall_half_height, double floor,
                 double mass, std::array<float, 4> rgba, bool origin_at_bottom);

}  // namespace fdb::sim::bullet
