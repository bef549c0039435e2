#include "policies/embedding.h"

#include <cctype>
#include <cmath>

#include "core/error.h"
#include "core/random.h"

namespace fdb::policies {

Eigen::VectorXf InstructionEmbedding(const std::string& instruction, int dim) {
  Eigen::VectorXf v = Eigen::VectorXf::Zero(dim);
  std::string word;
  auto flush = [&]() {
    if (word.empty()) return;
    const uint64_t h = core::StreamKey(0, word, 0);
    v[static_cast<int>(h % static_cast<uint64_t>(dim))] += (h >> 63) ? 1.0f : -1.0f;
    word.clear();
  };
  for (char c : instruction) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      word.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    } else {
      flush();
    }
  }
  flush();
  const float n = v.norm();
  if (n > 0) v /= n;
  return v;
}

EmbeddingNet::EmbeddingNet(int input_dim, int output_dim, uint64_t seed, int hidden)
    : w1_(hidden, input_dim), w2_(output_dim, hidden), b1_(hidden), hidden_(hidden) {
  FDB_CHECK(input_dim > 0 && output_dim > 0 && hidden > 0);
  core::Rng rng(seed, "embedding-net");
  const double s1 = 1.0 / std::sqrt(static_cast<double>(input_dim));
  for (int i = 0; i < w1_.size(); ++i) w1_.data()[i] = static_cast<float>(rng.Normal() * 2.0 * s1);
  for (int i = 0; i < b1_.size(); ++i) b1_[i] = static_cast<float>(rng.Normal() * 0.1);
  for (int i = 0; i < w2_.size(); ++i) w2_.data()[i] = static_cast<float>(rng.Normal());
}

void EmbeddingNet::Forward(const Eigen::VectorXf& x, float* out) const {
  FDB_CHECK(x.size() == w1_.cols());
  hidden_.noalias() = w1_ * x;
  hidden_ = (hidden_ + b1_).array().tanh();
  Eigen::Map<Eigen::VectorXf> o(out, w2_.rows());
  o.noalias() = w2_ * hidden_;
  o *= 1.0f / std::sqrt(static_cast<float>(hidden_.size()));
}

}  // namespace fdb::policies
