#include "sim/env.h"

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "sim/predicates.h"

namespace fdb::sim {

const ObjectState& Observation::object(const std::string& name) const {
  for (const ObjectState& o : objects) {
    if (o.name == name) return o;
  }
  FDB_CHECK_MSG(false, "observation has no object " + name);
  return objects.front();
}

const ObjectState& Observation::site(const std::string& name) const {
  for (const ObjectState& o : sites) {
    if (o.name == name) return o;
  }
  for (const ObjectState& o : targets) {
    if (o.name == name) return o;
  }
  FDB_CHECK_MSG(false, "observation has no site " + name);
  return sites.front();
}

double Observation::joint(const std::string& name) const {
  for (const auto& [n, q] : joints) {
    if (n == name) return q;
  }
  FDB_CHECK_MSG(false, "observation has no joint " + name);
  return 0;
}

Env::Env(const Scene& scene, EnvConfig config)
    : scene_(scene),
      config_(config),
      substeps_(config.substeps > 0
                    ? config.substeps
                    : static_cast<int>(std::lround(
                          1.0 / (scene.task().ControlHz() * scene.model()->opt.timestep)))),
      data_(MakeData(scene.model())),
      controller_(scene.model(), scene.panda(), config.osc),
      view_(scene, data_.get()) {
  controller_.SetPosture(scene.task().HomeJoints());
  init_states_ = LoadInitStates(scene);
}

core::Rng InitStateRng(const Task& task, uint64_t seed) {
  return core::Rng(seed, "init/" + task.Suite() + "/" + task.Name());
}

void Env::Reset(uint64_t seed, int init_index) {
  if (init_states_ && init_index >= 0 && init_index < init_states_->count()) {
    ApplyInitState(scene_, data_.get(), *init_states_, init_index);
  } else {
    core::Rng rng = InitStateRng(scene_.task(), seed);
    SampleInitialState(scene_, data_.get(), rng);
  }
  step_ = 0;
  state_ = EpisodeState();
  state_.variant = EpisodeVariant(scene_.task(), seed);
  instruction_ = scene_.task().Instruction(state_.variant);
  // settle: hold the home pose with the gripper open
  const Action noop = {0, 0, 0, 0, 0, 0, -1};
  for (int i = 0; i < config_.settle_steps; ++i) PhysicsStep(noop);
}

void Env::PhysicsStep(const Action& action, std::vector<double>* ctrl_log) {
  const mjModel* m = scene_.model();
  mjData* d = data_.get();
  controller_.SetAction(d, action);
  for (int i = 0; i < substeps_; ++i) {
    controller_.Apply(m, d);
    if (ctrl_log) ctrl_log->insert(ctrl_log->end(), d->ctrl, d->ctrl + m->nu);
    mj_step(m, d);
  }
}

EnvSnapshot Env::Snapshot() const {
  EnvSnapshot s;
  s.data = MakeData(scene_.model());
  mj_copyData(s.data.get(), scene_.model(), data_.get());
  s.controller = controller_;
  s.step = step_;
  s.state = state_;
  s.instruction = instruction_;
  return s;
}

void Env::Restore(const EnvSnapshot& s) {
  FDB_CHECK(s.data && s.controller);
  mj_copyData(data_.get(), scene_.model(), s.data.get());
  controller_ = *s.controller;
  step_ = s.step;
  state_ = s.state;
  instruction_ = s.instruction;
}

void Env::Load(const EnvState& s) {
  const auto* snap = dynamic_cast<const EnvSnapshot*>(&s);
  FDB_CHECK_MSG(snap != nullptr, "Env::Load: not a MuJoCo snapshot");
  Restore(*snap);
}

std::string Env::Difference(const EnvState& s) const {
  const auto* snap = dynamic_cast<const EnvSnapshot*>(&s);
  FDB_CHECK_MSG(snap != nullptr && snap->data, "Env::Difference: not a MuJoCo snapshot");
  return StateDifference(scene_.model(), data_.get(), snap->data.get());
}

std::string StateDifference(const mjModel* m, const mjData* a, const mjData* b) {
  auto same = [](const mjtNum* x, const mjtNum* y, int n) { return n == 0 || std::memcmp(x, y, sizeof(mjtNum) * n) == 0; };
  if (!same(&a->time, &b->time, 1)) return "time";
  if (!same(a->qpos, b->qpos, m->nq)) return "qpos";
  if (!same(a->qvel, b->qvel, m->nv)) return "qvel";
  if (!same(a->act, b->act, m->na)) return "act";
  if (!same(a->ctrl, b->ctrl, m->nu)) return "ctrl";
  if (!same(a->qacc_warmstart, b->qacc_warmstart, m->nv)) return "qacc_warmstart";
  if (!same(a->mocap_pos, b->mocap_pos, 3 * m->nmocap)) return "mocap_pos";
  if (!same(a->mocap_quat, b->mocap_quat, 4 * m->nmocap)) return "mocap_quat";
  return "";
}

void Env::Step(const Action& action) { Step(action, nullptr); }

void Env::Step(const Action& action, std::vector<double>* ctrl_log) {
  PhysicsStep(action, ctrl_log);
  ++step_;
  scene_.task().Update(MjSceneQuery(scene_, data_.get()), &state_);
}

bool Env::Success() const {
  return scene_.task().Success(MjSceneQuery(scene_, data_.get()), state_);
}

Observation Env::Observe() const {
  const mjModel* m = scene_.model();
  const mjData* d = data_.get();
  const PandaIndex& idx = scene_.panda();
  Observation obs;
  obs.step = step_;
  obs.variant = state_.variant;
  obs.instruction = &instruction_;
  const double* p = d->site_xpos + 3 * idx.grip_site;
  const double* r = d->site_xmat + 9 * idx.grip_site;
  obs.ee_pos = {p[0], p[1], p[2]};
  obs.ee_rot << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  obs.gripper_opening = d->qpos[idx.finger_left_qpos] + d->qpos[idx.finger_right_qpos];
  for (int k = 0; k < 7; ++k) {
    obs.joint_pos[k] = d->qpos[idx.qpos[k]];
    obs.joint_vel[k] = d->qvel[idx.dof[k]];
  }
  auto box_of = [&](int body) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != body || m->geom_contype[g] == 0) continue;
      for (int i = 0; i < 3; ++i) {
        h[i] = std::max(h[i], std::abs(m->geom_pos[3 * g + i]) + m->geom_size[3 * g + i]);
      }
    }
    return h;
  };
  for (const std::string& name : scene_.task().Objects()) {
    const int b = scene_.body(name);
    ObjectState o;
    o.name = name;
    o.pos = {d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]};
    o.quat = Eigen::Quaterniond(d->xquat[4 * b], d->xquat[4 * b + 1], d->xquat[4 * b + 2],
                                d->xquat[4 * b + 3]);
    o.half_extent = box_of(b);
    obs.objects.push_back(std::move(o));
  }
  auto site_state = [&](const std::string& name) {
    const int s = scene_.site(name);
    ObjectState t;
    t.name = name;
    t.pos = {d->site_xpos[3 * s], d->site_xpos[3 * s + 1], d->site_xpos[3 * s + 2]};
    double q[4];
    mju_mat2Quat(q, d->site_xmat + 9 * s);
    t.quat = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    t.half_extent = {m->site_size[3 * s], m->site_size[3 * s + 1], m->site_size[3 * s + 2]};
    return t;
  };
  for (const Subgoal& g : scene_.task().Plan(state_.variant)) obs.targets.push_back(site_state(g.target));
  for (const std::string& name : scene_.task().ObservedSites()) obs.sites.push_back(site_state(name));
  for (const std::string& name : scene_.task().ObservedJoints()) {
    obs.joints.emplace_back(name, d->qpos[m->jnt_qposadr[scene_.joint(name)]]);
  }
  obs.table_top = scene_.table_top();
  return obs;
}

}  // namespace fdb::sim
