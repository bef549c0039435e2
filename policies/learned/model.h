// The network of the learned VLA-like policies (DESIGN.md, policies/learned): what a VLA sees
// (two camera images, proprioception, the instruction's words) through
//   per camera: Conv2d -> ReLU -> Conv2d -> ReLU -> Conv2d -> SpatialSoftmax   ([2 C, B] keypoints)
//   words:      Embedding -> mean over the instruction -> Dense + GELU          ([word_dim, B])
//   proprio:    Dense + GELU                                                    ([word_dim, B])
//   trunk:      z_0 = W_in [keypoints; words; proprio] + b_in, then L residual FiLM blocks
//               z_{l+1} = z_l + GELU(W_l ((1 + g_l) * LN_l(z_l) + b_l) + c_l),
//               (g_l, b_l) = a Dense map of the word features (the instruction conditions
//               every layer), and h = LN_out(z_L)                               ([width, B])
//   head:       nn::CategoricalHead (arch "openvla") or nn::FlowHead (arch "flow") on h.
// The trunk's states z_1..z_L are the policy's layers; its width is the embedding dimension.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "nn/conv.h"
#include "nn/dense.h"
#include "nn/heads.h"
#include "nn/layers.h"
#include "nn/params.h"

namespace fdb::policies::learned {

struct ModelConfig {
  std::string arch = "openvla";  // "openvla": 7 tokens over 256 bins; "flow": action chunks
  int image_size = 64;           // square camera images, agentview and eye-in-hand
  // the images' multisamples per pixel (sim::MakeOsMesaRenderer): -1 = the scene's (MuJoCo's
  // 4), 0 = none. Written to a policy file only when not -1, so the files trained before it
  // existed keep their bytes; absent means -1.
  int image_samples = -1;
  int cameras = 2;
  std::vector<int> channels = {16, 32, 64};  // the encoder's convolutions
  std::vector<int> kernels = {5, 3, 3};
  std::vector<int> strides = {2, 2, 2};
  int width = 256;               // trunk width = embedding dimension
  int trunk_layers = 4;
  int word_dim = 64;
  int vocab = 1;                 // words known to the policy (index 0 = unknown)
  int proprio_dim = 10;          // sim::kProprioDim
  int action_dim = 7;
  int bins = 256;                // openvla
  int horizon = 50;              // flow: actions per chunk
  int flow_layers = 3;
  int euler_steps = 10;
  // flow: the velocity network, "mlp" over the flattened chunk or "tokens", one token per
  // action step (nn::FlowHeadConfig::tokens). Written to a policy file only when "tokens",
  // so the files trained before it existed keep their bytes; absent means "mlp".
  std::string flow_net = "mlp";
};
nlohmann::json ToJson(const ModelConfig& c);
// throws fdb::Error naming a missing, unknown or bad field
ModelConfig ModelConfigFromJson(const nlohmann::json& j);

// One batch of inputs, B samples as columns.
struct Inputs {
  std::vector<nn::Mat> images;               // per camera [3 * S * S, B], CHW, values in [-1, 1]
  nn::Mat proprio;                           // [proprio_dim, B], normalised
  std::vector<std::vector<int32_t>> words;   // per sample, word ids (at least one)
  int batch() const { return static_cast<int>(proprio.cols()); }
};

class VlaNet {
 public:
  explicit VlaNet(const ModelConfig& config);
  const ModelConfig& config() const { return c_; }
  int64_t param_count() const { return layout_.size(); }
  const nn::ParamLayout& layout() const { return layout_; }
  void Init(float* p, uint64_t seed) const;

  // intermediate values of one forward pass (reused across calls)
  struct Cache {
    struct Camera {
      std::vector<nn::Mat> act;  // conv outputs (pre-activation for the last), post-ReLU before
      std::vector<nn::Conv2d::Cache> conv;
      nn::SpatialSoftmax::Cache ss;
      nn::Mat keypoints, dkeypoints, dcur, dnext;
    };
    std::vector<Camera> cams;
    nn::Mat words_flat, word_mean, word_pre, word_feat, prop_pre, prop_feat, film;
    std::vector<int32_t> word_ids;
    nn::Mat trunk_in, dtrunk_in;
    std::vector<nn::Mat> z, u, v, pre;   // per block
    std::vector<nn::LayerNorm::Cache> ln;
    nn::LayerNorm::Cache ln_out;
    nn::Mat h, dz, dtmp, dv, du, dfilm, dword_feat, dword_pre, dword_mean, dprop, dprop_pre;
    nn::Mat scratch;
  };
  // h [width, B]; cache.z[1..L] hold the trunk's layers.
  const nn::Mat& Trunk(const float* p, const Inputs& in, Cache& cache) const;
  // back through the trunk and encoders from dL/dh; grad += dL/dparams.
  void TrunkBackward(const float* p, const Inputs& in, const nn::Mat& dh, Cache& cache,
                     float* grad) const;

  const nn::CategoricalHead* token_head() const { return tokens_.get(); }
  const nn::FlowHead* flow_head() const { return flow_.get(); }
  // multiply-accumulates of one trunk pass per sample (the encoder dominates)
  double TrunkMacsPerSample() const;

 private:
  ModelConfig c_;
  nn::ParamLayout layout_;
  std::vector<std::vector<nn::Conv2d>> convs_;  // per camera
  std::vector<nn::SpatialSoftmax> ss_;
  nn::Embedding words_;
  nn::Dense word_dense_, prop_dense_, film_dense_, in_dense_;
  std::vector<nn::Dense> blocks_;
  std::vector<nn::LayerNorm> lns_;
  nn::LayerNorm ln_out_;
  std::unique_ptr<nn::CategoricalHead> tokens_;
  std::unique_ptr<nn::FlowHead> flow_;
};

}  // namespace fdb::policies::learned
