#include "sim/bullet/xarm_env.h"

#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "sim/env.h"

namespace fdb::sim::bullet {

const SiteSpec& BulletSceneQuery::Site(const std::string& name) const {
  for (const SiteSpec& s : sites_)
    if (s.name == name) return s;
  throw Error("xarm scene: no site named '" + name + "'");
}

int BulletSceneQuery::Body(const std::string& name) const {
  return name == "gripper" ? XArmWorld::kGripper : w_.FindBody(name);
}

Eigen::Vector3d BulletSceneQuery::BodyPos(const std::string& body) const { return w_.BodyPose(w_.FindBody(body)).pos; }

Eigen::Quaterniond BulletSceneQuery::BodyQuat(const std::string& body) const {
  return Eigen::Quaterniond(w_.BodyPose(w_.FindBody(body)).rot);
}

Eigen::Vector3d BulletSceneQuery::SitePos(const std::string& site) const {
  const SiteSpec& s = Site(site);
  const Pose p = w_.BodyPose(w_.FindBody(s.body));
  return p.pos + p.rot * s.offset;
}

Eigen::Matrix3d BulletSceneQuery::SiteRot(const std::string& site) const {
  return w_.BodyPose(w_.FindBody(Site(site).body)).rot;
}

Eigen::Vector3d BulletSceneQuery::SiteSize(const std::string& site) const { return Site(site).half_extents; }

bool BulletSceneQuery::InContact(const std::string& body_a, const std::string& body_b) const {
  return w_.InContact(Body(body_a), Body(body_b));
}

double BulletSceneQuery::JointPos(const std::string& joint) const {
  throw Error("xarm scene: no articulated joint '" + joint + "' (the xArm scenes have none)");
}

XArmEnv::XArmEnv(const XArmTask& task, XArmEnvConfig config) : task_(task), config_(std::move(config)), sites_(task.Sites()) {
  if (task.ControlHz() != config_.arm.control_hz)
    throw Error("xarm: task " + task.Name() + " runs at " + std::to_string(task.ControlHz()) + " Hz, the arm at " +
                std::to_string(config_.arm.control_hz));
  const std::vector<BodySpec> bodies = task.Bodies();
  for (const Placement& p : task.Placements()) {
    bool found = false;
    for (const BodySpec& b : bodies) found = found || b.name == p.body;
    if (!found) throw Error("xarm: task " + task.Name() + " places '" + p.body + "', which is not among its bodies");
  }
  Reset(0);
}

void XArmEnv::Reset(uint64_t seed) {
  state_ = {};
  state_.variant = EpisodeVariant(task_, seed);
  instruction_ = task_.Instruction(state_.variant);
  core::Rng rng = InitStateRng(task_, seed);
  world_ = std::make_unique<XArmWorld>(config_.arm);  // a fresh world: the same bits every time
  query_ = std::make_unique<BulletSceneQuery>(*world_, sites_);
  ArmJoints q = kXArmHome;
  for (double& v : q) v += rng.Uniform(-config_.start_joint_noise, config_.start_joint_noise);
  world_->SetArm(q);
  // every body of the scene, in the task's order; the placed ones uniform in their regions,
  // their footprints (circles around their extents) apart
  const Eigen::Vector2d origin = task_.WorkspaceOrigin();
  std::vector<std::pair<Eigen::Vector2d, double>> taken;
  const std::vector<Placement> placements = task_.Placements();
  for (BodySpec b : task_.Bodies()) {
    const Placement* place = nullptr;
    for (const Placement& p : placements)
      if (p.body == b.name) place = &p;
    if (place) {
      const double r = b.Extent().head<2>().norm();
      const Region& g = place->region;
      Eigen::Vector2d xy;
      for (int attempt = 0;; ++attempt) {
        xy = origin + Eigen::Vector2d(rng.Uniform(g.xmin, g.xmax), rng.Uniform(g.ymin, g.ymax));
        bool clear = true;
        for (const auto& [c, rc] : taken) clear = clear && (xy - c).norm() > r + rc + 0.005;
        if (clear) break;
        if (attempt == 200) throw Error("xarm: task " + task_.Name() + ": no room for '" + b.name + "' in its region");
      }
      taken.emplace_back(xy, r);
      b.pos = Eigen::Vector3d(xy.x(), xy.y(), place->half_height + 1e-4);
      b.yaw = place->yaw + rng.Uniform(-config_.yaw_noise, config_.yaw_noise);
    }
    world_->AddBody(b);
  }
  for (int k = 0; k < config_.settle_steps; ++k) world_->Step({0, 0, 0, 0, 0, 0, -1});
  step_ = 0;
}

void XArmEnv::Step(const Action& action) {
  world_->Step(action);
  ++step_;
  task_.Update(*query_, &state_);
}

bool XArmEnv::Success() const { return task_.Success(*query_, state_); }

Observation XArmEnv::Observe() const {
  Observation obs;
  obs.step = step_;
  obs.variant = state_.variant;
  obs.instruction = &instruction_;
  const Pose tcp = world_->Tcp();
  obs.ee_pos = tcp.pos;
  obs.ee_rot = tcp.rot;
  obs.gripper_opening = world_->GripperOpening();
  const ArmJoints q = world_->Joints(), v = world_->JointVelocities();
  for (size_t k = 0; k < 6; ++k) {
    obs.joint_pos[k] = q[k];
    obs.joint_vel[k] = v[k];
  }
  for (const std::string& name : task_.Objects()) {
    const int b = world_->FindBody(name);
    const Pose p = world_->BodyPose(b);
    obs.objects.push_back({name, p.pos, Eigen::Quaterniond(p.rot), world_->body_spec(b).Extent()});
  }
  auto site_state = [&](const std::string& name) {
    return ObjectState{name, query_->SitePos(name), Eigen::Quaterniond(query_->SiteRot(name)), query_->SiteSize(name)};
  };
  for (const Subgoal& g : task_.Plan(state_.variant)) obs.targets.push_back(site_state(g.target));
  for (const std::string& name : task_.ObservedSites()) obs.sites.push_back(site_state(name));
  obs.table_top = 0.0;
  return obs;
}

}  // namespace fdb::sim::bullet
