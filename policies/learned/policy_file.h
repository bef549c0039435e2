// A learned policy on disk (STYLE.md 14: a policy carries its own normalisation and config):
// core/framed.h's framing with the magic line "FDBENCH-POLICY", a JSON header (format
// version, the network's ModelConfig, the action normaliser, proprioception statistics, the
// vocabulary, the suite and control rate, the training configuration and command, the
// demonstrations' content hash, the training statistics) and the float32 weights as the
// payload. Loading rejects another format version, another architecture than asked for, a
// weight count that does not match the config, and truncated or corrupted files, naming the
// file.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nn/action_codec.h"
#include "nn/params.h"
#include "policies/learned/model.h"

namespace fdb::policies::learned {

constexpr int kPolicyFormatVersion = 1;

struct PolicyFile {
  ModelConfig model;
  nn::ActionNormalizer actions;
  std::vector<float> proprio_mean, proprio_std;  // [proprio_dim]
  std::vector<std::string> vocab;                // word id -> word; vocab[0] = "<unk>"
  std::string suite;
  int control_hz = 20;
  int execute_steps = 1;       // actions executed per inference (flow: 5 of each 50-chunk)
  nlohmann::json training = nlohmann::json::object();  // config, command, statistics
  std::string demos_hash;      // content hash of the demonstrations trained on
  nn::FloatVector params;
};

void SavePolicy(const std::string& path, const PolicyFile& f);
// expect_arch: "" accepts either architecture, else "openvla" or "flow".
PolicyFile LoadPolicy(const std::string& path, const std::string& expect_arch = "");

}  // namespace fdb::policies::learned
