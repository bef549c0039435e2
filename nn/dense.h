// Dense layers and MLPs over batches of columns ([in, B] -> [out, B]), plus the sigmoid head
// and the per-step MLP backbone. Initialisation: nn/init.h.
#pragma once

#include <string>
#include <vector>

#include "nn/sequence.h"

namespace fdb::nn {

enum class Activation { kIdentity, kRelu, kTanh, kSigmoid };
Activation ParseActivation(const std::string& name);  // "identity", "relu", "tanh", "sigmoid"

// y = act(W x + b)
class Dense {
 public:
  Dense(int in, int out, Activation act = Activation::kIdentity);
  int in() const { return in_; }
  int out() const { return out_; }
  void Register(ParamLayout& layout, const std::string& name);
  void Init(float* p, core::Rng& rng) const;
  void Forward(const float* p, const Mat& x, Mat& y) const;
  // dy is dL/dy (after the activation); y is this layer's output from Forward.
  void Backward(const float* p, const Mat& x, const Mat& y, const Mat& dy, float* grad, Mat* dx,
                Mat& scratch) const;
  const Slot& w() const { return w_; }
  const Slot& b() const { return b_; }

 private:
  int in_, out_;
  Activation act_;
  Slot w_, b_;
};

// A stack of Dense layers: `hidden_act` between layers, `out_act` after the last.
class Mlp {
 public:
  Mlp(std::vector<int> dims, Activation hidden_act = Activation::kRelu,
      Activation out_act = Activation::kIdentity);
  void Register(ParamLayout& layout, const std::string& name);
  void Init(float* p, core::Rng& rng) const;
  // activations[i] is the output of layer i; the last one is the network's output.
  struct Cache {
    std::vector<Mat> act;
    Mat scratch, dcur, dnext;
  };
  const Mat& Forward(const float* p, const Mat& x, Cache& cache) const;
  void Backward(const float* p, const Mat& x, const Mat& dy, Cache& cache, float* grad,
                Mat* dx) const;
  int in() const { return layers_.front().in(); }
  int out() const { return layers_.back().out(); }
  const std::vector<Dense>& layers() const { return layers_; }

 private:
  std::vector<Dense> layers_;
};

// Per-step backbone: y_t = relu(W x_t + b), no temporal context (the MLP of the ablation).
class MlpBackbone : public SequenceModel {
 public:
  MlpBackbone(int in_dim, int hidden) : d_(in_dim), h_(hidden), dense_(in_dim, hidden, Activation::kRelu) {}
  std::string Kind() const override { return "mlp"; }
  int in_dim() const override { return d_; }
  int out_dim() const override { return h_; }
  void Register(ParamLayout& layout) override { dense_.Register(layout, "mlp"); }
  void Init(float* p, core::Rng& rng) const override { dense_.Init(p, rng); }
  void Forward(const float* p, const Mat& x, int T, int B, Mat& y, SeqCache& cache) const override;
  void Backward(const float* p, const Mat& x, const Mat& dy, int T, int B, SeqCache& cache,
                float* grad, Mat* dx) const override;
  StreamState NewStream(int capacity) const override;
  void Step(const float* p, const float* x, StreamState& state, float* y) const override;
  double ForwardMacsPerStep(int) const override { return double(d_) * h_; }

 private:
  int d_, h_;
  Dense dense_;
};

}  // namespace fdb::nn
