#include "sim/failure.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace fdb::sim {

namespace {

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

MjFailureView::MjFailureView(const Scene& scene, const mjData* d) : scene_(scene), d_(d) {
  const mjModel* m = scene.model();
  robot_.assign(m->nbody, 0);
  hand_.assign(m->nbody, 0);
  for (int b = 0; b < m->nbody; ++b) {
    robot_[b] = Under(m, b, scene.panda().link0_body);
    hand_[b] = Under(m, b, scene.panda().hand_body);
  }
}

int MjFailureView::FindBody(const std::string& name) const {
  return mj_name2id(scene_.model(), mjOBJ_BODY, name.c_str());
}
std::string MjFailureView::BodyName(int body) const {
  const mjModel* m = scene_.model();
  return m->names + m->name_bodyadr[body];
}
int MjFailureView::FindSite(const std::string& name) const {
  return mj_name2id(scene_.model(), mjOBJ_SITE, name.c_str());
}
int MjFailureView::FindJoint(const std::string& name) const {
  return mj_name2id(scene_.model(), mjOBJ_JOINT, name.c_str());
}
Eigen::Vector3d MjFailureView::BodyPos(int b) const {
  return {d_->xpos[3 * b], d_->xpos[3 * b + 1], d_->xpos[3 * b + 2]};
}
Eigen::Quaterniond MjFailureView::BodyQuat(int b) const {
  return Eigen::Quaterniond(d_->xquat[4 * b], d_->xquat[4 * b + 1], d_->xquat[4 * b + 2], d_->xquat[4 * b + 3]);
}
Eigen::Vector3d MjFailureView::HandPos() const { return Eigen::Vector3d(d_->site_xpos + 3 * scene_.panda().grip_site); }

bool MjFailureView::InSite(const Eigen::Vector3d& p, int site, double margin) const {
  const mjModel* m = scene_.model();
  const Eigen::Vector3d c(d_->site_xpos + 3 * site);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(d_->site_xmat + 9 * site);
  const Eigen::Vector3d local = r.transpose() * (p - c);
  const double* s = m->site_size + 3 * site;
  double hx = s[0], hy = s[1], hz = s[2];
  if (m->site_type[site] == mjGEOM_SPHERE) hy = hz = s[0];
  if (m->site_type[site] == mjGEOM_CYLINDER) hy = s[0], hz = s[1];
  return InSiteRegion(local, {hx, hy, hz}, margin);
}

void MjFailureView::RobotContacts(std::vector<Contact>* out) const {
  const mjModel* m = scene_.model();
  out->clear();
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
    if (robot_[b1] == robot_[b2]) continue;
    mjtNum f[6];
    mj_contactForce(m, d_, i, f);
    out->push_back({robot_[b1] ? b1 : b2, robot_[b1] ? b2 : b1, std::abs(f[0])});
  }
}

FailureTracker::FailureTracker(const Scene& scene, const std::vector<Subgoal>& plan, FailureTrackerConfig config)
    : FailureTracker(MjFailureView(scene, nullptr), plan, config) {
  scene_ = &scene;
}

MjFailureView& FailureTracker::Mj(const mjData* d) {
  FDB_CHECK(scene_ != nullptr);
  if (!mj_view_) mj_view_.emplace(*scene_, d);
  mj_view_->set_data(d);
  return *mj_view_;
}
void FailureTracker::Start(const mjData* d) { Start(Mj(d)); }
void FailureTracker::Update(const mjData* d, int step) { Update(Mj(d), step); }

FailureTracker::FailureTracker(const FailureView& world, const std::vector<Subgoal>& plan,
                               FailureTrackerConfig config)
    : config_(config) {
  const std::string& task = world.task().Name();
  watched_of_body_.assign(size_t(world.NumBodies()), -1);
  auto body = [&](const std::string& name) {
    const int b = world.FindBody(name);
    if (b < 0) throw Error("task " + task + ": the failure tracker finds no body '" + name + "'");
    return b;
  };
  auto watch = [&](const std::string& name) -> Watched& {
    const int b = body(name);
    if (watched_of_body_[b] < 0) {
      watched_of_body_[b] = static_cast<int>(objects_.size());
      objects_.push_back({});
      objects_.back().body = b;
      objects_.back().name = name;
    }
    return objects_[watched_of_body_[b]];
  };
  for (const Placement& p : world.task().Placements()) watch(p.body);
  for (const Subgoal& g : plan) {
    Progress pr;
    pr.skill = g.skill;
    const int target = g.target.empty() ? -1 : world.FindSite(g.target);
    if (!g.target.empty() && target < 0)
      throw Error("task " + task + ": the failure tracker finds no site '" + g.target + "'");
    if (!g.joint.empty()) {
      WatchedJoint j;
      j.joint = world.FindJoint(g.joint);
      if (j.joint < 0) throw Error("task " + task + ": the failure tracker finds no joint '" + g.joint + "'");
      j.goal = g.joint_goal;
      pr.joint = static_cast<int>(joints_.size());
      joints_.push_back(j);
    }
    const int b = g.object.empty() ? -1 : world.FindBody(g.object);
    // the movable bodies of the plan (a pressed button may be a fixture: not watched)
    if (b >= 0 && (watched_of_body_[b] >= 0 || world.IsMovable(b))) {
      Watched& w = watch(g.object);
      w.in_plan = true;
      pr.object = watched_of_body_[b];
      if (target >= 0) {
        w.near_sites.push_back(target);
        pr.sites.push_back(target);
        if (g.skill == Skill::kPickPlace || g.skill == Skill::kInsert) w.goal_sites.push_back(target);
      }
    }
    if (pr.object >= 0 || pr.joint >= 0) progress_.push_back(pr);
  }
}

double FailureTracker::ObjectMeasure(const FailureView& world, const Progress& g) const {
  const double none = std::numeric_limits<double>::infinity();
  if (g.object < 0) return none;
  const Watched& w = objects_[size_t(g.object)];
  const Eigen::Vector3d p = world.BodyPos(w.body);
  switch (g.skill) {
    case Skill::kPickPlace:
    case Skill::kInsert:
    case Skill::kPour: {
      double d = none;
      for (int s : g.sites) d = std::min(d, (p - world.SitePos(s)).norm());
      return d;
    }
    case Skill::kPickUp: return -(p.z() - w.init_pos.z());
    case Skill::kTakeOut: return -(p - w.init_pos).norm();
    default: return none;
  }
}

double FailureTracker::JointMeasure(const FailureView& world, const Progress& g) const {
  if (g.joint < 0) return std::numeric_limits<double>::infinity();
  const WatchedJoint& j = joints_[size_t(g.joint)];
  return -j.sign * (world.JointPos(j.joint) - j.start);
}

void FailureTracker::Start(const FailureView& world) {
  for (Watched& w : objects_) {
    w.init_pos = world.BodyPos(w.body);
    w.init_quat = world.BodyQuat(w.body);
    w.lifted = w.achieved = false;
    w.in_goal_steps = 0;
  }
  for (WatchedJoint& j : joints_) {
    const double q0 = world.JointPos(j.joint);
    j.sign = j.goal >= q0 ? 1.0 : -1.0;
    j.start = q0;
    j.achieved = false;
  }
  for (Progress& g : progress_) {
    g.best_object = ObjectMeasure(world, g);
    g.best_joint = JointMeasure(world, g);
  }
  ee_.clear();
  progress_steps_.clear();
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
  int n = 0;
  size_t joint = 0;
  for (const Subgoal& g : plan) {
    if (!g.joint.empty()) {
      if (joint >= joints_.size() || !joints_[joint++].achieved) break;
    } else if (g.skill == Skill::kPickPlace || g.skill == Skill::kInsert) {
      const auto w = std::find_if(objects_.begin(), objects_.end(), [&](const Watched& o) { return o.name == g.object; });
      if (w == objects_.end() || !w->achieved) break;
    } else {
      break;
    }
    ++n;
  }
  return n;
}

void FailureTracker::Update(const FailureView& world, int step) {
  ee_.push_back(world.HandPos());

  // contacts: which watched objects the hand touches, and hard robot contacts
  std::vector<char> touched(objects_.size(), 0);
  world.RobotContacts(&contacts_);
  for (const FailureView::Contact& c : contacts_) {
    const int r = c.robot_body, o = c.other_body;
    if (o == 0) continue;
    const int w = watched_of_body_[size_t(o)];
    if (world.IsHand(r) && w >= 0) touched[w] = 1;
    if (w >= 0 && objects_[w].in_plan) continue;
    if (c.normal_force > config_.collision_force) Record(step, core::FailureType::kCollision, world.BodyName(o));
  }

  for (size_t i = 0; i < objects_.size(); ++i) {
    Watched& w = objects_[i];
    const Eigen::Vector3d p = world.BodyPos(w.body);
    const bool raised = p.z() > w.init_pos.z() + config_.lift;
    const bool lifted = touched[i] && raised;
    if (!w.in_plan) {
      if (lifted) Record(step, core::FailureType::kWrongObject, w.name);
      if ((p - w.init_pos).head<2>().norm() > config_.shove)
        Record(step, core::FailureType::kCollision, w.name);
    }
    // drop: the hand lost a lifted object in mid-air, away from where it should go
    if (w.in_plan && w.lifted && !touched[i] && raised) {
      bool near = false;
      for (int s : w.near_sites) near |= world.InSite(p, s, 0.05);
      if (!near) Record(step, core::FailureType::kDrop, w.name);
    }
    w.lifted = lifted;
    if (!touched[i] && Tilt(world.BodyQuat(w.body), w.init_quat) > config_.tilt) {
      bool in_goal = false;
      for (int s : w.goal_sites) in_goal |= world.InSite(p, s, 0.0);
      if (!in_goal) Record(step, core::FailureType::kCollision, w.name + " knocked over");
    }
    // goal regions: resting inside for 5 steps achieves it; leaving it afterwards violates it
    if (!w.goal_sites.empty()) {
      bool in = false, near = false;
      for (int s : w.goal_sites) {
        in |= world.InSite(p, s, 0.0);
        near |= world.InSite(p, s, config_.goal_margin);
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
    const double q = world.JointPos(j.joint);
    if (j.sign * (q - j.goal) >= 0) j.achieved = true;
    if (j.achieved && j.sign * (q - j.goal) < -0.05 * std::max(1.0, std::abs(j.goal))) {
      Record(step, core::FailureType::kGoalViolation, "fixture joint went back");
      j.achieved = false;
    }
  }
  // progress: a measure beats its best by the margin (so a jiggle or a drift does not count)
  auto beat = [&](double now, double* best) {
    if (std::isfinite(now) && now < *best - config_.progress) {
      *best = now;
      if (progress_steps_.empty() || progress_steps_.back() != step) progress_steps_.push_back(step);
    }
  };
  for (Progress& g : progress_) {
    beat(ObjectMeasure(world, g), &g.best_object);
    beat(JointMeasure(world, g), &g.best_joint);
  }
}

std::optional<FailureEvent> FailureTracker::Onset(bool success, int length) const {
  if (success || length <= 0) return std::nullopt;
  // the hand stayed within hover_radius of where a stretch of `steps` steps began, from step a
  auto hovers = [&](int a, int steps) {
    int t = a + 1;
    while (t < a + steps && (ee_[size_t(t)] - ee_[size_t(a)]).norm() < config_.hover_radius) ++t;
    return t == a + steps;
  };
  // the last progress before step `until` (0 when there was none)
  auto progress_before = [&](int until) {
    const auto after = std::lower_bound(progress_steps_.begin(), progress_steps_.end(), until);
    return after == progress_steps_.begin() ? 0 : *std::prev(after);
  };
  // idle: the first stretch of idle_steps from step `from` on that ends by step `until`
  auto idled = [&](int from, int until) -> std::optional<int> {
    until = std::min(until, static_cast<int>(ee_.size()));
    for (int a = from; a + config_.idle_steps <= until; ++a)
      if (hovers(a, config_.idle_steps)) return a;
    return std::nullopt;
  };
  if (first_ && first_->step < length) {
    if (const auto a = idled(progress_before(first_->step), first_->step))
      return FailureEvent{*a, core::FailureType::kStuck, "the hand idled without progress before " + first_->detail};
    return first_;
  }
  const int last = std::min(length, static_cast<int>(ee_.size())) - 1;
  if (last < 0) return FailureEvent{0, core::FailureType::kOther, "no steps"};
  const int progress = std::clamp(progress_before(last + 1), 0, last);
  // where the hand's final hover began (within hover_radius of where it ended)
  int t0 = last;
  while (t0 > 0 && (ee_[t0 - 1] - ee_[last]).norm() < config_.hover_radius) --t0;
  // the same idling without an event: a hand that idled after its last progress, then moved
  // on without progress (to hover elsewhere, or to wander), failed where it began to idle
  if (const auto a = idled(progress, t0))
    return FailureEvent{*a, core::FailureType::kStuck, "the hand idled without progress, and made none after"};
  // stuck: the hand hovered about where it ended, without progress, through the end
  t0 = std::max(t0, progress);
  if (last - t0 + 1 >= config_.still_steps)
    return FailureEvent{t0, core::FailureType::kStuck, "the hand hovered where it ended, without progress"};
  return FailureEvent{progress, core::FailureType::kOther, "no subgoal progress after this step"};
}

}  // namespace fdb::sim
