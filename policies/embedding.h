// A frozen, seeded random network that turns a policy's internal state into the embedding a
// monitor sees: h = W2 tanh(W1 x + b1) / sqrt(hidden), with x the concatenation of the
// state features and an instruction embedding. Stand-ins use it so that the embedding
// carries what the policy "thinks" (perceived poses, plan phase, intended action).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace fdb::policies {

// Hashed signed bag of words of the lower-cased instruction, L2-normalised, dim entries.
Eigen::VectorXf InstructionEmbedding(const std::string& instruction, int dim);

class EmbeddingNet {
 public:
  // Weights drawn from core::Rng(seed, "embedding-net"): same seed, same network.
  EmbeddingNet(int input_dim, int output_dim, uint64_t seed, int hidden = 128);
  int input_dim() const { return static_cast<int>(w1_.cols()); }
  int output_dim() const { return static_cast<int>(w2_.rows()); }
  // out must have output_dim() entries
  void Forward(const Eigen::VectorXf& x, float* out) const;

 private:
  Eigen::MatrixXf w1_, w2_;
  Eigen::VectorXf b1_;
  mutable Eigen::VectorXf hidden_;
};

}  // namespace fdb::policies
