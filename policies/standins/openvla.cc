// openvla: the autoregressive stand-in (issue 3). One inference per step, its action
// de-tokenised from 7 tokens over 256 bins, with per-token probability and entropy; the
// least competent of the LIBERO stand-ins (the paper's OpenVLA succeeds on about half).
#include "policies/standins/competence.h"

namespace fdb::policies {

std::unique_ptr<Policy> MakeOpenVla(const PolicyConfig& config) {
  CompetenceProfile p;
  p.name = "openvla";
  p.chunk = 1;
  p.replan = 1;
  p.tokens = true;
  p.layers = true;
  p.perception_bias = 0.009;
  p.perception_noise = 0.004;
  p.grasp_misalign = 0.007;
  p.place_error = 0.016;
  p.confusion = 0.06;
  p.release_hazard = 0.003;
  p.stall_hazard = 0.002;
  p.stall_mean = 30;
  p.speed_min = 0.6;
  p.action_noise = 0.065;
  p.sample_sigma = 0.06;
  p.net_seed = 0x0be7a1;
  return std::make_unique<CompetencePolicy>(p, config);
}

}  // namespace fdb::policies
