#include "sim/failure.h"

#include <algorithm>
#include <cmath>

namespace fdb::sim {

namespace {

Eigen::Vector3d BodyPos(const mjData* d, int b) {
  return {d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]};
}
Eigen::Quaterniond BodyQuat(const mjData* d, int b) {
  return Eigen::Quaterniond(d->xquat[4 * b], d->xquat[4 * b + 1], d->xquat[4 * b + 2],
                            d->xquat[4 * b + 3]);
}
// the angle between the bodies' z axes now and at the start
double Tilt(const Eigen::Quaterniond& now, const Eigen::Quaterniond& start) {
  const double c = (now * Eigen::Vector3d::UnitZ()).dot(start * Eigen::Vector3d::UnitZ());
  return std::acos(std::clamp(c, -1.0, 1.0));
}
bool Under(const mjModel* m, int body, int root) {
  for (int b = body; b > 0; b = m->body_parentid[b]) {
    if (b == root) return true;
  }
  return false;
}

}  // namespace

FailureTracker::FailureTracker(const Scene& scene, const std::vector<Subgoal>& plan,
                               FailureTrackerConfig config)
    : scene_(scene), config_(config) {
  const mjModel* m = scene.model();
  robot_.assign(m->nbody, 0);
  hand_.assign(m->nbody, 0);
  for (int b = 0; b < m->nbody; ++b) {
    robot_[b] = Under(m, b, scene.panda().link0_body);
    hand_[b] = Under(m, b, scene.panda().hand_body);
  }
  watched_of_body_.assign(m->nbody, -1);
  auto watch = [&](const std::string& name) -> Watched& {
    const int b = scene.body(name);
    if (watched_of_body_[b] < 0) {
      watched_of_body_[b] = static_cast<int>(objects_.size());
      objects_.push_back({});
      objects_.back().body = b;
      objects_.back().name = name;
    }
    return objects_[watched_of_body_[b]];
  };
  for (const Placement& p : scene.task().Placements()) watch(p.body);
  for (const Subgoal& g : plan) {
    if (!g.joint.empty()) {
      WatchedJoint j;
      j.qpos = m->jnt_qposadr[scene.joint(g.joint)];
      j.goal = g.joint_goal;
      joints_.push_back(j);
    }
    // the movable bodies of the plan (a pressed button may be a fixture: not watched)
    if (g.object.empty() || mj_name2id(m, mjOBJ_BODY, g.object.c_str()) < 0) continue;
    const int b = scene.body(g.object);
    if (watched_of_body_[b] < 0 && m->body_jntnum[b] == 0) continue;
    Watched& w = watch(g.object);
    w.in_plan = true;
    if (!g.target.empty()) {
      const int s = scene.site(g.target);
      w.near_sites.push_back(s);
      if (g.skill == Skill::kPickPlace || g.skill == Skill::kInsert) w.goal_sites.push_back(s);
    }
  }
}

void FailureTracker::Start(const mjData* d) {
  for (Watched& w : objects_) {
    w.init_pos = w.last_pos = BodyPos(d, w.body);
    w.init_quat = BodyQuat(d, w.body);
    w.lifted = w.achieved = false;
    w.in_goal_steps = 0;
  }
  for (WatchedJoint& j : joints_) {
    const double q0 = d->qpos[j.qpos];
    j.sign = j.goal >= q0 ? 1.0 : -1.0;
    j.last = q0;
    j.achieved = false;
  }
  ee_.clear();
  last_plan_motion_ = 0;
  first_.reset();
  events_.clear();
}

void FailureTracker::Record(int step, core::FailureType type, const std::string& detail) {
  if (!first_) first_ = FailureEvent{step, type, detail};
  for (const FailureEvent& e : events_)
    if (e.type == type && e.detail == detail) return;
  events_.push_back(FailureEvent{step, type, detail});
}

int FailureTracker::AchievedPrefix(const std::vector<Subgoal>& plan) const {
  const mjModel* m = scene_.model();
  int n = 0;
  size_t joint = 0;
  for (const Subgoal& g : plan) {
    if (!g.joint.empty()) {
      if (joint >= joints_.size() || !joints_[joint++].achieved) break;
    } else if (g.skill == Skill::kPickPlace || g.skill == Skill::kInsert) {
      const int b = mj_name2id(m, mjOBJ_BODY, g.object.c_str());
      if (b < 0 || watched_of_body_[b] < 0 || !objects_[watched_of_body_[b]].achieved) break;
    } else {
      break;
    }
    ++n;
  }
  return n;
}

bool FailureTracker::InSite(const Eigen::Vector3d& p, int site, double margin,
                            const mjData* d) const {
  const mjModel* m = scene_.model();
  const Eigen::Vector3d c(d->site_xpos + 3 * site);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d->site_xmat + 9 * site);
  const Eigen::Vector3d local = r.transpose() * (p - c);
  const double* s = m->site_size + 3 * site;
  double hx = s[0], hy = s[1], hz = s[2];
  if (m->site_type[site] == mjGEOM_SPHERE) hy = hz = s[0];
  if (m->site_type[site] == mjGEOM_CYLINDER) hy = s[0], hz = s[1];
  return std::abs(local.x()) <= hx + margin && std::abs(local.y()) <= hy + margin &&
         local.z() >= -hz - 0.03 - margin && local.z() <= hz + 0.10 + margin;
}

void FailureTracker::Update(const mjData* d, int step) {
  const mjModel* m = scene_.model();
  ee_.emplace_back(d->site_xpos + 3 * scene_.panda().grip_site);

  // contacts: which watched objects the hand touches, and hard robot contacts
  std::vector<char> touched(objects_.size(), 0);
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
    for (int k = 0; k < 2; ++k) {
      const int r = k == 0 ? b1 : b2, o = k == 0 ? b2 : b1;
      if (!robot_[r] || robot_[o] || o == 0) continue;
      const int w = watched_of_body_[o];
      if (hand_[r] && w >= 0) touched[w] = 1;
      if (w >= 0 && objects_[w].in_plan) continue;
      mjtNum f[6];
      mj_contactForce(m, d, i, f);
      if (std::abs(f[0]) > config_.collision_force) {
        Record(step, core::FailureType::kCollision, m->names + m->name_bodyadr[o]);
      }
    }
  }

  for (size_t i = 0; i < objects_.size(); ++i) {
    Watched& w = objects_[i];
    const Eigen::Vector3d p = BodyPos(d, w.body);
    const bool raised = p.z() > w.init_pos.z() + config_.lift;
    const bool lifted = touched[i] && raised;
    if (w.in_plan && (p - w.last_pos).norm() > 0.005) {
      last_plan_motion_ = step;
      w.last_pos = p;
    }
    if (!w.in_plan) {
      if (lifted) Record(step, core::FailureType::kWrongObject, w.name);
      if ((p - w.init_pos).head<2>().norm() > config_.shove)
        Record(step, core::FailureType::kCollision, w.name);
    }
    // drop: the hand lost a lifted object in mid-air, away from where it should go
    if (w.in_plan && w.lifted && !touched[i] && raised) {
      bool near = false;
      for (int s : w.near_sites) near |= InSite(p, s, 0.05, d);
      if (!near) Record(step, core::FailureType::kDrop, w.name);
    }
    w.lifted = lifted;
    if (!touched[i] && Tilt(BodyQuat(d, w.body), w.init_quat) > config_.tilt) {
      bool in_goal = false;
      for (int s : w.goal_sites) in_goal |= InSite(p, s, 0.0, d);
      if (!in_goal) Record(step, core::FailureType::kCollision, w.name + " knocked over");
    }
    // goal regions: resting inside for 5 steps achieves it; leaving it afterwards violates it
    if (!w.goal_sites.empty()) {
      bool in = false, near = false;
      for (int s : w.goal_sites) {
        in |= InSite(p, s, 0.0, d);
        near |= InSite(p, s, config_.goal_margin, d);
      }
      w.in_goal_steps = (in && !touched[i]) ? w.in_goal_steps + 1 : 0;
      if (w.in_goal_steps >= 5) w.achieved = true;
      if (w.achieved && !near) {
        Record(step, core::FailureType::kGoalViolation, w.name + " left its target");
        w.achieved = false;
      }
    }
  }
  for (WatchedJoint& j : joints_) {
    const double q = d->qpos[j.qpos];
    if (std::abs(q - j.last) > 0.005) {
      last_plan_motion_ = step;
      j.last = q;
    }
    if (j.sign * (q - j.goal) >= 0) j.achieved = true;
    if (j.achieved && j.sign * (q - j.goal) < -0.05 * std::max(1.0, std::abs(j.goal))) {
      Record(step, core::FailureType::kGoalViolation, "fixture joint went back");
      j.achieved = false;
    }
  }
}

std::optional<FailureEvent> FailureTracker::Onset(bool success, int length) const {
  if (success || length <= 0) return std::nullopt;
  if (first_ && first_->step < length) return first_;
  const int last = std::min(length, static_cast<int>(ee_.size())) - 1;
  if (last < 0) return FailureEvent{0, core::FailureType::kOther, "no steps"};
  // stuck: the hand stayed put through the end of the episode
  int t0 = last;
  while (t0 > 0 && (ee_[t0 - 1] - ee_[last]).norm() < config_.still_radius) --t0;
  if (last - t0 + 1 >= config_.still_steps)
    return FailureEvent{t0, core::FailureType::kStuck, "the hand stopped moving"};
  return FailureEvent{std::clamp(last_plan_motion_, 0, last), core::FailureType::kOther,
                      "no progress after the plan's objects or fixtures last moved"};
}

}  // namespace fdb::sim
