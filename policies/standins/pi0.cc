// pi0 and pi05: the flow-matching style stand-ins (issue 3). An inference every 5 steps
// predicts a 50-step chunk of which the first 5 are executed; perception is refreshed only
// at inferences. pi0 is the competent LIBERO stand-in (the paper's pi0 succeeds on about
// 84 %), pi05 runs on VLABench (about 40 %), where telling similar objects apart matters.
#include "policies/standins/competence.h"

namespace fdb::policies {

namespace {
CompetenceProfile Chunked(const char* name) {
  CompetenceProfile p;
  p.name = name;
  p.chunk = 50;
  p.replan = 5;
  return p;
}
}  // namespace

std::unique_ptr<Policy> MakePi0(const PolicyConfig& config) {
  CompetenceProfile p = Chunked("pi0");
  p.perception_bias = 0.005;
  p.perception_noise = 0.002;
  p.grasp_misalign = 0.0035;
  p.place_error = 0.01;
  p.confusion = 0.025;
  p.release_hazard = 0.0004;
  p.stall_hazard = 0.0005;
  p.stall_mean = 25;
  p.speed_min = 0.8;
  p.action_noise = 0.04;
  p.sample_sigma = 0.05;
  p.net_seed = 0x9101;
  return std::make_unique<CompetencePolicy>(p, config);
}

std::unique_ptr<Policy> MakePi05(const PolicyConfig& config) {
  CompetenceProfile p = Chunked("pi05");
  p.perception_bias = 0.013;
  p.perception_noise = 0.003;
  p.grasp_misalign = 0.009;
  p.place_error = 0.025;
  p.confusion = 0.45;
  p.release_hazard = 0.005;
  p.stall_hazard = 0.0035;
  p.stall_mean = 25;
  p.speed_min = 0.65;
  p.action_noise = 0.06;
  p.sample_sigma = 0.06;
  p.net_seed = 0x9105;
  return std::make_unique<CompetencePolicy>(p, config);
}

}  // namespace fdb::policies
