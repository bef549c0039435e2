// Action heads of the learned VLA-like policies, conditioned on a trunk state h [in_dim, B]:
// - CategoricalHead (OpenVLA): K action tokens (7) over V bins (256), predicted
//   autoregressively (token i sees h and tokens 0..i-1), each from a hidden state s_i of
//   `width` floats followed by an output projection to V logits. Trained with cross-entropy
//   under teacher forcing; decoded greedily or by sampling at a temperature.
//   Architecture (W = width), for sample b and token i:
//     u_i = W_h h + b_h + P_i + sum_{j<i} E_j[tok_j]     W_h [W, in_dim], P [W, K] positions,
//                                                        E_j [W, V] the table of token j's value
//     g_i = gelu(u_i)
//     s_i = g_i + W_2 gelu(W_1 g_i + b_1) + b_2          a residual GELU block, W_1, W_2 [W, W]
//     logits_i = W_o s_i + b_o                           W_o [V, W]
//   (gelu in its tanh form), so s_i depends on h and tokens 0..i-1 only, through two GELU
//   layers. Loss = mean over the B K predictions of -log softmax(logits_i)[target_i], with the
//   targets as the previous tokens (teacher forcing; all K predictions in one batched pass).
//   Decode runs the K steps in order, each batched over the B columns. Parameters
//   "<name>.in.w/.in.b/.pos/.fc1.w/.fc1.b/.fc2.w/.fc2.b/.out.w/.out.b/.tok_emb" (tok_emb holds
//   E_0..E_{K-2} side by side, absent when K = 1), all initialised U(-1/sqrt(fan_in), +), with
//   fan_in = in_dim for in.*, width for the rest (embeddings included).
// - FlowHead (pi0 / openpi): a velocity network v(x_t, t, h) over action chunks [H, A],
//   trained with the flow-matching objective x_t = t eps + (1 - t) a, target u = eps - a,
//   t ~ Beta(1.5, 1) * 0.999 + 0.001, mean squared error; sampled by Euler steps from t = 1
//   (noise) to t = 0, N chunks from N noise columns in one batched pass.
//   Architecture (C = H A, W = width, L = layers), conditioning on h and t at every hidden
//   layer (pi0's action expert sees them at every layer) with residual hidden layers:
//     temb(t) = [sin(2 pi t / P_k); cos(2 pi t / P_k)], k < time_dim / 2, periods P_k geometric
//               from 4e-3 to 4 (openpi's posemb_sincos)
//     c   = gelu(W_ch h + W_ct temb(t) + b_c)            the conditioning vector [W], once per
//                                                        (sample, t); W_ch [W, in_dim]
//     a_1 = gelu(W_x x_t + W_t temb(t) + W_h h + b_1)     one Linear over [x_t; temb; h]
//     a_l = a_{l-1} + gelu(W_l a_{l-1} + U_l c + b_l),   l = 2..L, W_l, U_l [W, W]
//     v = W_o a_L + b_o                                  W_o [C, W]
//   (measured on 3 demonstrations, 1,500 steps: final flow loss 0.059 at width 128 / chunk
//   4x7 and 0.16 at width 64 / chunk 8x7, against 0.091 and 0.56 with the conditioning at the
//   first layer only and no residuals; residuals alone 0.060 and 0.22). Parameters
//   "<name>.in.wx/.in.wt/.in.wh/.in.b", "<name>.cond.wh/.cond.wt/.cond.b",
//   "<name>.hidden<l>.w/.b/.u" (l = 1..L-1, holding W_{l+1}, b_{l+1}, U_{l+1}), "<name>.out.w/.b",
//   U(-1/sqrt(fan_in), +) with fan_in = C + time_dim + in_dim for in.*, in_dim + time_dim for
//   cond.*, 2 W for hidden* (one Linear over [a_{l-1}; c]) and W for out.*. Sampling computes
//   W_h h + b_1 and W_ch h + b_c once per call, and W_t temb(t), c and U_l c + b_l once per
//   Euler step (one column when h is shared).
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
  // The teacher-forced logits [bins, B * tokens] (column b * tokens + i predicts token i of
  // sample b from tokens[b * tokens + j], j < i) and, when not null, the states s_i
  // [width, B * tokens]. logits must not be one of cache's matrices.
  void Logits(const float* p, const Mat& h, const std::vector<int32_t>& tokens, Cache& cache,
              Mat& logits, Mat* states) const;

  struct Decoded {
    std::vector<int32_t> tokens;  // [B * tokens], sample-major as in Loss
    std::vector<float> prob;      // [B * tokens] the chosen token's probability (temperature 1)
    std::vector<float> entropy;   // [B * tokens] entropy (nats) of the temperature-1 distribution
    Mat states;                   // [width, B * tokens] hidden state s_i of each prediction
  };
  // Decodes B samples (one per column of h): temperature <= 0 is greedy (argmax, lowest index
  // on ties); otherwise each token is drawn from softmax(logits / temperature) with `rng`
  // (draws in sample-major order, so results do not depend on threads): B * tokens uniforms
  // are drawn from rng first, in the order of `tokens`, and each token is their inverse-CDF
  // pick. Greedy decoding draws nothing.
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
  // The velocity network's shape:
  // - false ("mlp"): one MLP over the flattened chunk, [x_t; temb; h] -> W -> ... -> H * A.
  //   Its first layer projects the H * A noisy actions onto W units, so from H * A > W on it
  //   cannot pass x_t through, and the flow's target (x_t - a) / t is out of its reach.
  // - true ("tokens"): every action step is a token (pi0's action expert): token k is
  //   x_t[k] (A values) plus a learned position embedding plus the conditioning c(h, t); each
  //   further layer mixes the H tokens of a chunk (a learned H x H map per layer, MLP-Mixer
  //   style, starting at none) and then the channels, residually; the output projection
  //   gives each token's A velocities. The hidden state before that projection, averaged
  //   over the chunk's tokens, is the head's hidden state (SAFE's pi0 feature).
  bool tokens = false;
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
  // The same with eps ~ N(0, 1) and t ~ SampleTime drawn from rng (column by column: t_b,
  // then the chunk's normals eps[:, b]).
  double Loss(const float* p, const Mat& h, const Mat& actions, core::Rng& rng,
              Cache& cache, float* grad, Mat* dh) const;
  // N chunks from the N columns of noise [chunk, N]; h is [in_dim, N] or [in_dim, 1] (shared
  // by every sample). chunks [chunk, N]. hidden (when not null) [width, N]: the last hidden
  // layer (before the output projection) at the final Euler step (tokens: averaged over the
  // chunk's H tokens). Step k = 0..steps-1 is
  // x <- x - v(x, 1 - k / steps, h) / steps.
  void Sample(const float* p, const Mat& h, const Mat& noise, Cache& cache, Mat& chunks,
              Mat* hidden) const;

 private:
  void RegisterTokens(ParamLayout& layout, const std::string& name);
  double TokensLossGiven(const float* p, const Mat& h, const Mat& actions, const Mat& eps,
                         const Vec& t, Cache& cache, float* grad, Mat* dh) const;
  void TokensSample(const float* p, const Mat& h, const Mat& noise, Cache& cache, Mat& chunks,
                    Mat* hidden) const;
  // the tokens network's velocities v [A, N * H] at x [chunk, N] (read as [A, N * H]) given
  // the conditioning cv [W, N] (or [W, 1], shared), in cache.m; every layer's z, a and mixed
  // input stay there for the backward pass
  void TokensForward(const float* p, const float* x, int64_t n, const Mat& cv, Cache& cache) const;
  FlowHeadConfig c_;
  std::vector<Slot> slots_;
};

}  // namespace fdb::nn
