// Element-wise activations, layer normalisation and token embeddings over batches of columns
// ([dim, B]). Backward passes accumulate (+=) into the caller's flat gradient buffer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/random.h"
#include "nn/params.h"

namespace fdb::nn {

// GELU in its tanh form (GPT-2; PyTorch's approximate="tanh"):
//   gelu(x) = 0.5 x (1 + tanh(sqrt(2/pi) (x + 0.044715 x^3)))
void Gelu(const Mat& x, Mat& y);
void GeluBackward(const Mat& x, const Mat& dy, Mat& dx);  // dx = dy * gelu'(x), x the input
void Relu(const Mat& x, Mat& y);
void ReluBackward(const Mat& x, const Mat& dy, Mat& dx);  // dx = dy * [x > 0]

// y = gamma * (x - mean) / sqrt(var + eps) + beta over each column's `dim` rows (biased
// variance, as PyTorch's LayerNorm). gamma starts at 1, beta at 0.
class LayerNorm {
 public:
  explicit LayerNorm(int dim, float eps = 1e-5f);
  int dim() const { return dim_; }
  void Register(ParamLayout& layout, const std::string& name);  // "<name>.gamma", "<name>.beta"
  void Init(float* p) const;
  struct Cache {
    Mat xhat;  // [dim, B] normalised input
    Vec rstd;  // [B] 1 / sqrt(var + eps)
  };
  void Forward(const float* p, const Mat& x, Mat& y, Cache& cache) const;
  void Backward(const float* p, const Mat& dy, const Cache& cache, float* grad, Mat* dx) const;

 private:
  int dim_;
  float eps_;
  Slot gamma_, beta_;
};

// A table of `vocab` vectors of `dim` floats, stored as a [dim, vocab] matrix; y[:, b] is the
// column of ids[b]. Initialised N(0, 1) as PyTorch's nn.Embedding.
class Embedding {
 public:
  Embedding(int vocab, int dim);
  int vocab() const { return vocab_; }
  int dim() const { return dim_; }
  void Register(ParamLayout& layout, const std::string& name);  // "<name>.table"
  void Init(float* p, core::Rng& rng) const;
  // ids must lie in [0, vocab) (FDB_CHECK: callers validate outside input first)
  void Forward(const float* p, const std::vector<int32_t>& ids, Mat& y) const;
  void Backward(const std::vector<int32_t>& ids, const Mat& dy, float* grad) const;
  const Slot& table() const { return table_; }

 private:
  int vocab_, dim_;
  Slot table_;
};

}  // namespace fdb::nn
