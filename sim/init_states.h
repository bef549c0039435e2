// Fixed initial states, stored with the suite as LIBERO ships its init files: per task, N full
// qpos vectors in assets/init_states/<suite>/<task>.json, written by `fdbench init-states` from
// a seed. Env::Reset(seed, k) starts episode k from stored state k, so every policy, seed and
// method sees the same starts; indices past the stored count (and tasks without a file) fall
// back to sampling from the episode seed. A state is the full qpos and ctrl (velocities are zero),
// as full-precision doubles: the default
// file is what sampling with collection seed 0 gives, bit for bit.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/scene.h"

namespace fdb::sim {

struct InitStates {
  uint64_t seed = 0;                     // the collection seed they were sampled with
  int nq = 0, nu = 0;
  std::vector<std::vector<double>> qpos;  // one full qpos per state
  std::vector<std::vector<double>> ctrl;  // and its ctrl (the gripper's opening; arm torques 0)
  int count() const { return static_cast<int>(qpos.size()); }
};

// "init_states/<suite>/<task>.json", relative to the assets folder.
std::string InitStatesFile(const Task& task);
// The stored states of the scene's task; nullopt when there is no file. A corrupt file, a
// wrong task or an nq that disagrees with the model is an fdb::Error naming the file.
std::optional<InitStates> LoadInitStates(const Scene& scene);
// The same from a parsed document (`name` for errors): checks format_version, suite and task,
// nq and every value finite.
InitStates InitStatesFromJson(const std::string& json_text, const Scene& scene, const std::string& name);
// The same for a task on any engine whose states hold nq coordinates and nu controls.
InitStates InitStatesFromJson(const std::string& json_text, const Task& task, int nq, int nu, const std::string& name);
std::string InitStatesToJson(const InitStates& states, const Task& task);

// One state per seed, exactly as Env::Reset samples it for that seed (before settling).
InitStates SampleInitStates(const Scene& scene, const std::vector<uint64_t>& seeds);
// mj_resetData, stored state k's qpos and ctrl, mj_forward.
void ApplyInitState(const Scene& scene, mjData* d, const InitStates& states, int k);

}  // namespace fdb::sim
