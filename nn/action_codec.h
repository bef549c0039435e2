// Action normalisation and tokenisation as OpenVLA does it: per dimension, the 1st and 99th
// percentiles of the training actions map to [-1, 1] (values beyond are clipped); dimensions
// marked absolute (the gripper) are only clipped to [-1, 1]. Tokens are 256 uniform bins on
// [-1, 1]; a token decodes to its bin's centre.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace fdb::nn {

class ActionNormalizer {
 public:
  ActionNormalizer() = default;
  // actions: n rows of dim floats (row-major, row r at actions + r * dim). absolute[j] marks
  // dimensions left unnormalised. Throws fdb::Error on n == 0 or a non-finite value.
  static ActionNormalizer Fit(const float* actions, int64_t n, int dim,
                              const std::vector<bool>& absolute);
  int dim() const { return static_cast<int>(low_.size()); }
  void Normalize(const float* a, float* out) const;    // dim floats each
  void Unnormalize(const float* n, float* out) const;  // the inverse on [-1, 1]
  const std::vector<float>& low() const { return low_; }    // q01 per dimension
  const std::vector<float>& high() const { return high_; }  // q99 per dimension
  const std::vector<bool>& absolute() const { return absolute_; }
  nlohmann::json ToJson() const;
  // throws fdb::Error naming the bad field
  static ActionNormalizer FromJson(const nlohmann::json& j);

 private:
  std::vector<float> low_, high_;
  std::vector<bool> absolute_;
};

// x in [-1, 1] (clipped first) -> bin in [0, bins): floor((x + 1) / 2 * bins), the top edge
// in the last bin.
int32_t Tokenize(float x, int bins = 256);
// the centre of the bin: -1 + (token + 0.5) * 2 / bins
float Detokenize(int32_t token, int bins = 256);

}  // namespace fdb::nn
