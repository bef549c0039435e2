// `fdbench export --format libero-hdf5 DATASET OUT.hdf5` (issue 19): a dataset (rollouts or
// demonstrations) in the HDF5 layout that LIBERO's and robomimic's loaders read, so a researcher
// can train their own policy on fdbench's demonstrations with those tools or inspect rollouts
// with h5py (docs/rollout-format.md, "HDF5 export"):
//
//   data                      attrs: total, env_name, problem_info (JSON: problem_name,
//                             language_instruction, domain_name), env_args (JSON),
//                             macros_image_convention ("opencv": rows top to bottom),
//                             fdbench_dataset (JSON: suite, policy, dims, tasks, provenance)
//   data/demo_<i>             attrs: num_samples, episode_id, task, task_name,
//                             language_instruction, success, failure_type, onset_step (-1: none),
//                             seed (decimal string)
//   data/demo_<i>/actions     float64 [T, 7] (the 7-D delta end-effector action)
//   data/demo_<i>/dones       uint8 [T] (1 at the last step)
//   data/demo_<i>/rewards     uint8 [T] (1 at the last step of a success)
//   data/demo_<i>/robot_states float64 [T, 9]: gripper_states, ee_pos, ee quaternion (x, y, z, w)
//   data/demo_<i>/obs/ee_pos, ee_ori (axis-angle), ee_states (both), gripper_states (the two
//                             fingers, +-opening / 2): float64, from proprio.npy
//   data/demo_<i>/obs/<camera>_rgb  uint8 [T, H, W, 3] where images were recorded
//                             (agentview_rgb, eye_in_hand_rgb)
//
// Episodes go in manifest order (demo_0 is the first exported). The file is written to a
// temporary name and renamed into place.
#pragma once

#include <string>
#include <vector>

namespace fdb::bench {

struct ExportConfig {
  std::string format = "libero-hdf5";
  std::string dataset;         // folder
  std::string out;             // .hdf5 file
  std::vector<int> tasks;      // only these task ids (empty = all)
  bool successes_only = false;
};

struct ExportSummary {
  int demos = 0;
  long long samples = 0;
};

// Throws fdb::Error naming the dataset, the file or the option.
ExportSummary ExportDataset(const ExportConfig& config);

}  // namespace fdb::bench
