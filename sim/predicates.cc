#include "sim/predicates.h"

#include <cmath>

namespace fdb::sim {

bool In(const SceneQuery& q, const std::string& object, const std::string& region_site) {
  const Eigen::Vector3d p = q.BodyPos(object);
  const Eigen::Vector3d c = q.SitePos(region_site);
  // the region's axis-aligned half extent: |R| * half-size
  const Eigen::Vector3d half = q.SiteRot(region_site).cwiseAbs() * q.SiteSize(region_site);
  const Eigen::Vector3d lo = c - half - Eigen::Vector3d(0, 0, 0.01);
  const Eigen::Vector3d hi = c + half;
  return (p.array() > lo.array()).all() && (p.array() < hi.array()).all();
}

bool OnObject(const SceneQuery& q, const std::string& object, const std::string& base) {
  const Eigen::Vector3d a = q.BodyPos(object);
  const Eigen::Vector3d b = q.BodyPos(base);
  if (b.z() > a.z()) return false;
  if ((a.head<2>() - b.head<2>()).norm() >= 0.03) return false;
  return q.InContact(object, base);
}

bool OnRegion(const SceneQuery& q, const std::string& object, const std::string& region_site,
              const std::string& contact_body) {
  const Eigen::Vector3d d =
      q.SiteRot(region_site).transpose() * (q.BodyPos(object) - q.SitePos(region_site));
  const Eigen::Vector3d s = q.SiteSize(region_site);
  if (!(d.z() > s.z() - 0.005 && d.z() < s.z() + 0.10)) return false;
  if (std::abs(d.x()) >= s.x() || std::abs(d.y()) >= s.y()) return false;
  return contact_body.empty() || q.InContact(object, contact_body);
}

}  // namespace fdb::sim
