#include "sim/tasks/libero10/libero10_task.h"

namespace fdb::sim::libero10 {

void SetJointUniform(const Scene& scene, mjData* d, const std::string& joint, double lo, double hi,
                     core::Rng& rng) {
  const mjModel* m = scene.model();
  const int j = scene.joint(joint);
  d->qpos[m->jnt_qposadr[j]] = rng.Uniform(lo, hi);
  d->qvel[m->jnt_dofadr[j]] = 0;
}

}  // namespace fdb::sim::libero10
