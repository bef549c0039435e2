#include "sim/task.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace fdb::sim {

namespace {

// axis-aligned half extent (x, y) and the origin's height above the body's lowest point,
// from the body's collision boxes (every movable object is built from boxes)
struct Footprint {
  double hx = 0, hy = 0, below = 0;
};

Footprint FootprintOf(const mjModel* m, int body) {
  Footprint f;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0)) {
      continue;
    }
    const double* s = m->geom_size + 3 * g;
    const double* p = m->geom_pos + 3 * g;
    double sx = s[0], sy = s[1], sz = s[2];
    if (m->geom_type[g] != mjGEOM_BOX) sx = sy = sz = m->geom_rbound[g];
    f.hx = std::max(f.hx, std::abs(p[0]) + sx);
    f.hy = std::max(f.hy, std::abs(p[1]) + sy);
    f.below = std::max(f.below, sz - p[2]);
  }
  return f;
}

}  // namespace

const char* SkillName(Skill s) {
  static const char* kNames[kNumSkills] = {"pick-place", "open",   "close",    "turn-on", "press",
                                           "pour",       "insert", "take-out", "pick-up"};
  return kNames[static_cast<int>(s)];
}

int EpisodeVariant(const Task& task, uint64_t seed) {
  const int n = task.NumVariants();
  if (n <= 1) return 0;
  core::Rng rng(seed, "variant/" + task.Suite() + "/" + task.Name());
  return static_cast<int>(rng.NextU64() % static_cast<uint64_t>(n));
}

void SampleInitialState(const Scene& scene, mjData* d, core::Rng& rng) {
  const mjModel* m = scene.model();
  mj_resetData(m, d);
  SetArmJoints(m, d, scene.panda(), scene.task().HomeJoints(), 0.04);

  struct Placed {
    double x, y, hx, hy;
  };
  std::vector<Placed> placed;
  for (const Placement& p : scene.task().Placements()) {
    const Footprint f = FootprintOf(m, scene.body(p.body));
    bool ok = false;
    double x = 0, y = 0;
    // rejection sampling against the footprints placed so far (LIBERO's regions rarely clash)
    for (int attempt = 0; attempt < 200 && !ok; ++attempt) {
      x = scene.workspace_origin().x() + rng.Uniform(p.region.xmin, p.region.xmax);
      y = scene.workspace_origin().y() + rng.Uniform(p.region.ymin, p.region.ymax);
      ok = std::none_of(placed.begin(), placed.end(), [&](const Placed& o) {
        return std::abs(o.x - x) < o.hx + f.hx + 0.003 && std::abs(o.y - y) < o.hy + f.hy + 0.003;
      });
    }
    FDB_CHECK_MSG(ok, "no collision-free initial position for " + p.body);
    placed.push_back({x, y, f.hx, f.hy});
    SetFreeBodyPose(scene, d, p.body, {x, y, scene.table_top() + f.below + 0.001}, p.yaw);
  }
  scene.task().InitFixtures(scene, d, rng);
  mj_forward(m, d);
}

}  // namespace fdb::sim
