// Action heads of the learned VLA-like policies, conditioned on a trunk state h [in_dim, B]:
// - CategoricalHead (OpenVLA): K action tokens (7) over V bins (256), predicted
//   autoregressively (token i sees h and tokens 0..i-1), each from a hidden state s_i of
//   `width` floats followed by an output projection to V logits. Trained with cross-entropy
//   under teacher forcing; decoded greedily or by sampling at a temperature.
// - FlowHead (pi0 / openpi): a velocity network v(x_t, t, h) over action chunks [H, A],
//   trained with the flow-matching objective x_t = t eps + (1 - t) a, target u = eps - a,
//   t ~ Beta(1.5, 1) * 0.999 + 0.001, mean squared error; sampled by Euler steps from t = 1
//   (noise) to t = 0, N chunks from N noise columns in one batched pass.
// Backward passes accumulate (+=) into the caller's flat gradient buffer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/random.h"
#include "nn/params.h"

namespace fdb::nn {

struct CategoricalHeadConfig {
  int in_dim = 256;
  int width = 256;   // hidden state per token (the policy's embedding width)
  int tokens = 7;
  int bins = 256;
};

class CategoricalHead {
 public:
  explicit CategoricalHead(const CategoricalHeadConfig& config);
  const CategoricalHeadConfig& config() const { return c_; }
  void Register(ParamLayout& layout, const std::string& name);
  void Init(float* p, core::Rng& rng) const;
  // workspace reused across calls (its use is private to heads.cc)
  struct Cache {
    std::vector<Mat> m;
    std::vector<Vec> v;
    std::vector<int32_t> ids;
  };
  // Teacher forcing: targets[b * tokens + i] is token i of sample b, in [0, bins). Returns the
  // mean cross-entropy over the B * tokens predictions. With grad != null, accumulates
  // d(mean CE)/dparams into grad and writes d(mean CE)/dh into *dh (when not null).
  double Loss(const float* p, const Mat& h, const std::vector<int32_t>& targets,
              Cache& cache, float* grad, Mat* dh) const;

  struct Decoded {
    std::vector<int32_t> tokens;  // [B * tokens], sample-major as in Loss
    std::vector<float> prob;      // [B * tokens] the chosen token's probability (temperature 1)
    std::vector<float> entropy;   // [B * tokens] entropy (nats) of the temperature-1 distribution
    Mat states;                   // [width, B * tokens] hidden state s_i of each prediction
  };
  // Decodes B samples (one per column of h): temperature <= 0 is greedy (argmax, lowest index
  // on ties); otherwise each token is drawn from softmax(logits / temperature) with `rng`
  // (draws in sample-major order, so results do not depend on threads).
  void Decode(const float* p, const Mat& h, float temperature, core::Rng* rng,
              Cache& cache, Decoded* out) const;

 private:
  CategoricalHeadConfig c_;
  std::vector<Slot> slots_;
};

struct FlowHeadConfig {
  int in_dim = 256;      // the trunk state it is conditioned on
  int horizon = 50;      // H, actions per chunk
  int action_dim = 7;    // A
  int width = 256;       // hidden width of the velocity network (the policy's embedding width)
  int layers = 3;        // hidden layers of the velocity network (>= 2)
  int time_dim = 32;     // sinusoidal embedding of t
  int euler_steps = 10;  // inference
};

class FlowHead {
 public:
  explicit FlowHead(const FlowHeadConfig& config);
  const FlowHeadConfig& config() const { return c_; }
  int chunk_size() const { return c_.horizon * c_.action_dim; }
  void Register(ParamLayout& layout, const std::string& name);
  void Init(float* p, core::Rng& rng) const;
  // workspace reused across calls (its use is private to heads.cc)
  struct Cache {
    std::vector<Mat> m;
    std::vector<Vec> v;
    std::vector<int32_t> ids;
  };
  // openpi's time distribution: Beta(1.5, 1) scaled into [0.001, 1].
  static float SampleTime(core::Rng& rng);
  // The loss for given noise eps [chunk, B] and times t [B]; actions [chunk, B], column b the
  // chunk of sample b flattened step-major (index k * A + j). Mean over B * chunk of
  // (v - (eps - a))^2. With grad != null accumulates the gradient and writes *dh.
  double LossGiven(const float* p, const Mat& h, const Mat& actions, const Mat& eps,
                   const Vec& t, Cache& cache, float* grad, Mat* dh) const;
  // The same with eps ~ N(0, 1) and t ~ SampleTime drawn from rng (column by column).
  double Loss(const float* p, const Mat& h, const Mat& actions, core::Rng& rng,
              Cache& cache, float* grad, Mat* dh) const;
  // N chunks from the N columns of noise [chunk, N]; h is [in_dim, N] or [in_dim, 1] (shared
  // by every sample). chunks [chunk, N]. hidden (when not null) [width, N]: the last hidden
  // layer (before the output projection) at the final Euler step.
  void Sample(const float* p, const Mat& h, const Mat& noise, Cache& cache, Mat& chunks,
              Mat* hidden) const;

 private:
  FlowHeadConfig c_;
  std::vector<Slot> slots_;
};

}  // namespace fdb::nn
