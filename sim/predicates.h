// Goal predicates with LIBERO's geometry (shared/reference/libero10.md), over SceneQuery.
#pragma once

#include <string>

#include "sim/scene.h"

namespace fdb::sim {

// In(A, region site): A's root-body origin inside the site's box, whose lower z bound is
// extended by 0.01 m. No contact needed.
bool In(const SceneQuery& q, const std::string& object, const std::string& region_site);

// On(A, B) for two objects: z_B <= z_A, A touches B, horizontal origin distance < 0.03 m.
bool OnObject(const SceneQuery& q, const std::string& object, const std::string& base);

// On(A, region site): with d = R^T (p_A - p_site): size_z - 0.005 < d_z < size_z + 0.10,
// |d_x| < size_x, |d_y| < size_y; when `contact_body` is not empty A must also touch it.
bool OnRegion(const SceneQuery& q, const std::string& object, const std::string& region_site,
              const std::string& contact_body = "");

}  // namespace fdb::sim
