// Episode: one recorded rollout, the unit every module exchanges (DESIGN.md, Contracts).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

namespace fdb::core {

// Row-major float32 matrix: rows are time steps, so a row is one contiguous step.
using MatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A dense float32 array of any rank in C order (for [T, L, d] and [M, N, H, A]).
struct TensorF {
  std::vector<int64_t> shape;
  std::vector<float> data;

  int64_t size() const;  // product of shape (1 for rank 0)
  float& at(std::initializer_list<int64_t> index);
  float at(std::initializer_list<int64_t> index) const;
};

// Camera images of an episode: uint8 RGB [T, V, H, W, 3] in C order (step, camera, row from
// the top, column, channel), the cameras named by the dataset's `cameras` list.
struct ImagesU8 {
  std::vector<int64_t> shape;
  std::vector<uint8_t> data;

  int64_t size() const {  // product of shape (1 for rank 0)
    int64_t n = 1;
    for (int64_t s : shape) n *= s;
    return n;
  }
};

// Failure types that the simulator can observe (issue 3); kNone for successes or unknown.
enum class FailureType { kNone, kDrop, kWrongObject, kCollision, kStuck, kGoalViolation, kOther };
const char* FailureTypeName(FailureType t);                  // "none", "drop", "wrong-object", ...
FailureType ParseFailureType(const std::string& name);       // throws fdb::Error on unknown names

struct Episode {
  int id = 0;            // unique within a dataset
  int task = 0;          // task id, an index into DatasetInfo::tasks' ids
  uint64_t seed = 0;     // the seed that produced it (0 for imported data)
  bool success = false;  // trajectory-level label from the task's success predicate
  int length = 0;        // T, the number of executed environment steps
  std::optional<int> onset_step;          // first irreversible failure event, when known
  FailureType failure_type = FailureType::kNone;
  std::string video;     // path relative to the dataset folder, empty when none
  std::string instruction;  // the episode's own instruction (VLABench draws one per episode)

  MatrixF embeddings;    // [T, d]
  MatrixF actions;       // [T, A]
  std::optional<TensorF> layers;          // [T, L, d]
  std::optional<TensorF> samples;         // [M, N, H, A]
  std::vector<int32_t> inference_steps;   // [M], step index of each inference (with samples)
  std::optional<MatrixF> token_prob;      // [T, K]
  std::optional<MatrixF> token_entropy;   // [T, K]
  // Per-step statistics of the policy's action samples that a recorder computed itself (real
  // rollouts whose raw samples were not kept, e.g. OpenVLA's "action/entropy_linkage.05"):
  // values [T, S], one column per name (the dataset's sample_stat_names).
  struct SampleStats {
    std::vector<std::string> names;
    MatrixF values;
    // the column called `name`, or -1
    int Column(const std::string& name) const;
  };
  std::optional<SampleStats> sample_stats;
  // what a learned policy perceives: rendered images [T, V, H, W, 3] and proprioception [T, P]
  // (sim::Proprio, P = sim::kProprioDim), row t being the observation that action t answered
  std::optional<ImagesU8> images;
  std::optional<MatrixF> proprio;
};

}  // namespace fdb::core
