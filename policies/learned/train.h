// Behaviour cloning of the learned VLA-like policies (`fdbench train-policy`): minibatch AdamW
// with linear warm-up and a cosine schedule, gradient-norm clipping, random-shift image
// augmentation (pad 4 px, crop back) and optional colour jitter, a progress bar with the loss
// and an ETA, and checkpoints every few minutes that a killed run resumes from with the same
// bits. Every random draw comes from a stream of (seed, purpose, step), and every product runs
// through thread-count-independent kernels, so 1 and 2 threads give the same weights.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fdb::policies::learned {

struct TrainConfig {
  std::string arch = "openvla";   // "openvla" or "flow"
  std::string demos;              // a folder written by `fdbench demos`
  // more such folders of the same suite (hand-off demonstrations), trained on with `demos`:
  // their episodes follow its, folder by folder; demos_per_task and tasks apply to each
  std::vector<std::string> more_demos;
  // a policy file to start from (a DAgger round fine-tunes the last one on the aggregated
  // demonstrations): its weights, action normaliser and proprioception statistics replace
  // the initialisation and the ones the demonstrations would give; its network must be the
  // one this configuration builds. The optimiser and the schedule start afresh.
  std::string init;
  std::string suite;              // checked against the demonstrations' suite when set
  int demos_per_task = 0;         // the first N demonstrations of each task; 0 = all
  std::vector<int> tasks;         // only these tasks' demonstrations; empty = every task
  int epochs = 20;
  int batch = 64;
  int width = 256;                // trunk width = embedding dimension
  int trunk_layers = 4;
  int horizon = 50;               // flow: actions per chunk
  int execute_steps = 0;          // flow: actions executed per chunk (0: 5, as openpi's LIBERO client)
  std::string flow_net = "mlp";   // flow: the velocity network, mlp or tokens (ModelConfig::flow_net)
  float lr = 3e-4f;
  float weight_decay = 1e-4f;
  int warmup_steps = 100;
  float grad_clip = 1.0f;         // global gradient-norm clip (0 = none)
  int shift_pad = 4;              // random shift; 0 disables it
  bool color_jitter = false;
  uint64_t seed = 0;
  int threads = 1;
  double checkpoint_seconds = 120;  // a checkpoint at the first step boundary past this
  int64_t stop_after_steps = 0;   // tests: stop (leaving the checkpoint) after this many steps
  std::string out;                // the policy file; its checkpoint is out + ".ckpt"
  bool quiet = false;
};
nlohmann::json ToJson(const TrainConfig& c);

// The command lines that regenerate a policy file bit for bit, with the placeholders DEMOS and
// OUT for the folders: `fdbench demos` as the demonstrations' provenance records it (suite,
// per_task, seed, noise, image_size) and `fdbench train-policy` with every option that
// changes the weights spelt out (the thread count and checkpoint interval do not). The policy
// file records both, and nothing that depends on the machine or the run (no paths, times or
// thread counts), so a rerun anywhere writes the same bytes.
// `placeholder` names the folder (DEMOS; DEMOS2, ... for more_demos); a hand-off recipe names
// its policy's weights HANDOFF (their content hash is in the recipe).
std::string DemosCommand(const nlohmann::json& demos_recipe, const std::string& placeholder = "DEMOS");
std::string TrainCommand(const TrainConfig& c);

struct TrainResult {
  std::vector<double> epoch_loss;  // mean training loss per epoch
  int64_t steps = 0;               // optimiser steps in all
  int64_t resumed_from_step = 0;   // 0 when the run started fresh
  int samples = 0;                 // training samples (demonstration steps) per epoch
  double seconds = 0;              // this invocation's training time
  double macs_per_step = 0;        // trunk multiply-accumulates per optimiser step (forward)
  bool finished = false;           // false when stopped by stop_after_steps
};

// Throws fdb::Error on bad configuration or demonstrations (an empty folder, episodes without
// images or proprioception, images of another size, non-finite actions), naming the input.
TrainResult TrainPolicy(const TrainConfig& config);

}  // namespace fdb::policies::learned
