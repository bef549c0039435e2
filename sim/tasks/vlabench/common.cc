#include "sim/tasks/vlabench/common.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace fdb::sim::vlabench {

std::string VlaTask::Target(int variant) const {
  const std::vector<std::string> targets = Targets();
  FDB_CHECK_MSG(variant >= 0 && variant < static_cast<int>(targets.size()),
                "variant " + std::to_string(variant) + " out of range for " + Name());
  return targets[variant];
}

std::string VlaTask::TargetName(int variant) const { return Spoken(Target(variant)); }

bool InsideSite(const SceneQuery& q, const Eigen::Vector3d& p, const std::string& site,
                double margin) {
  const Eigen::Vector3d d = q.SiteRot(site).transpose() * (p - q.SitePos(site));
  const Eigen::Vector3d s = q.SiteSize(site);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) > s[i] + margin) return false;
  }
  return true;
}

void PlaceInSlots(const Scene& scene, mjData* d, core::Rng& rng, const std::string& holder,
                  const std::vector<std::string>& bodies,
                  const std::vector<Eigen::Vector3d>& slots) {
  FDB_CHECK(bodies.size() <= slots.size());
  const mjModel* m = scene.model();
  const mjtNum* q = d->qpos + m->jnt_qposadr[m->body_jntadr[scene.body(holder)]];
  const Eigen::Vector3d origin(q[0], q[1], q[2]);
  std::vector<int> order(slots.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (int i = static_cast<int>(order.size()) - 1; i > 0; --i) {
    std::swap(order[i], order[rng.UniformInt(0, i)]);
  }
  for (size_t i = 0; i < bodies.size(); ++i) {
    SetFreeBodyPose(scene, d, bodies[i], origin + slots[order[i]], 0.0);
  }
}

std::string Spoken(const std::string& body) {
  std::string s = body;
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

}  // namespace fdb::sim::vlabench
