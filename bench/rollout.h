// One rollout: a policy drives an environment until the task succeeds or the step cap, and
// everything a monitor needs is recorded into a core::Episode.
#pragma once

#include <cstdint>
#include <string>

#include "core/episode.h"
#include "policies/policy.h"
#include "sim/env.h"
#include "sim/render.h"
#include "sim/video.h"

namespace fdb::bench {

struct RolloutOptions {
  sim::Renderer* renderer = nullptr;   // with video: renders the camera below every step
  sim::VideoWriter* video = nullptr;
  std::string camera = "agentview";
  std::vector<double>* ctrl_log = nullptr;  // benchmarks: every substep's ctrl, appended
};

// Runs one episode from (seed), starting from the task's stored initial state `init_index`
// (sim::Env::Reset), and returns it with id / task filled from the arguments.
core::Episode RunEpisode(sim::Env& env, policies::Policy& policy, int episode_id,
                         uint64_t seed, const RolloutOptions& options = {}, int init_index = -1);

}  // namespace fdb::bench
