// Hide-and-Seek (paper, section 4 and appendix C): a causal sequence model over window-pooled
// embeddings with a sigmoid head, trained from trajectory labels alone with
//   L = L_inter + lambda * L_intra   (L_intra switched on after the warmup epochs).
#pragma once

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "detector/conformal.h"
#include "detector/scorer.h"
#include "nn/adamw.h"
#include "nn/dense.h"
#include "nn/sequence.h"

namespace fdb::detector {

// Every hyperparameter, with the paper's global defaults (its hyperparameter tables).
struct HnsConfig {
  std::string backbone = "lstm";  // lstm, gru, transformer, mlp
  int hidden = 256;
  int window = 4;                 // pooling window w (used when FitOptions::window is 1)
  int context = 16;               // causal context in windows: 1, 4, 8, 16, or 0 = "all"
  int epochs = 300;
  int warmup_epochs = 50;
  int batch_size = 64;            // half failures, half successes (balanced sampler)
  float lr = 5e-4f;
  float weight_decay = 0.1f;
  float margin_inter = 1.0f;      // m_r
  float margin_intra = 0.2f;      // m_o
  float lambda_intra = 0.1f;      // lambda
  // "hide-and-seek", or "uniform": the ablation that gives every step its trajectory label,
  // a per-step hinge max(0, (1 + m_r)/2 - s_t) on failures and max(0, s_t - (1 - m_r)/2) on
  // successes, each class averaged over its steps
  // "inter-only" / "intra-only" are the component ablation: L = L_inter, or L = L_intra alone
  // (weight 1, on from the first epoch, since nothing else trains during a warmup)
  std::string loss = "hide-and-seek";
  // the anchor of L_intra: "spike" = t_onset = argmax (s_t - s_{t-1}) (the paper's choice),
  // "peak" = t_max = argmax s_t, "oracle" = the simulator's onset window of each training
  // failure (episodes without a known onset fall back to the spike)
  std::string onset_proxy = "spike";
  bool standardize = true;        // per-dimension z-scoring with training-set statistics
};

// JSON with one key per field ("context": "all" or a number); unknown keys and bad values
// are fdb::Error.
nlohmann::json ToJson(const HnsConfig& c);
HnsConfig HnsConfigFromJson(const nlohmann::json& j);
void Validate(const HnsConfig& c);  // throws fdb::Error naming the field
// Per-policy presets of the paper's tables: "default", "openvla-libero", "pi0-libero",
// "pi05-vlabench", "real-robot".
HnsConfig HnsPreset(const std::string& name);
std::vector<std::string> HnsPresetNames();

// The losses on a batch of score curves. s is [1, T * B] time-major (column t * B + b), with
// lengths[b] valid windows; ds (same shape) receives dL/ds, zero on padding.
struct LossValue {
  double total = 0, inter = 0, intra = 0;
  std::vector<int> onset;  // per failure in the batch: t_onset (0-based window), -1 otherwise
};
// t_onset = argmax_t (s_t - s_{t-1}) over t in [2, N] (1-based), returned 0-based; -1 for N < 2.
int ProxyOnset(const float* s, int n, int stride = 1);
// given_onset (optional, size B): the oracle onset window of each failure, -1 when unknown; used
// when c.onset_proxy is "oracle".
LossValue HnsLoss(const nn::Mat& s, int T, int B, const std::vector<int>& lengths,
                  const std::vector<bool>& failed, const HnsConfig& c, bool intra_on, nn::Mat* ds,
                  const std::vector<int>* given_onset = nullptr);

struct TrainStats {
  std::vector<double> epoch_loss;
  std::vector<double> epoch_seconds;  // wall time of each epoch (the first one allocates the batch)
  double seconds = 0;          // training time, earlier parts of a resumed fit included
  double resumed_seconds = 0;  // of which carried in from a checkpoint (0 for a fresh fit)
  double flops = 0;  // multiply-adds x 2 of the sequence model's GEMMs, forward + backward
  // unrolled sequences seen by the forward passes (padding included), and those the backward
  // passes ran over (only sequences whose score carries a gradient go through the backward)
  int64_t sequences = 0, sequences_backward = 0;
};

class HideAndSeek : public FailureScorer {
 public:
  explicit HideAndSeek(HnsConfig config = {});
  std::string Name() const override { return "hide-and-seek"; }
  void Fit(const std::vector<const core::Episode*>& train, const FitOptions& options) override;
  std::vector<float> Score(const core::Episode& episode) const override;
  // Scores of already pooled windows [N, d] (standardisation applied here).
  std::vector<float> ScoreWindows(const core::MatrixF& windows) const;
  // Fit on pooled window sequences directly (what Fit calls after pooling).
  // onset_windows (optional): each failure's known onset window (-1 unknown), for the oracle proxy.
  void FitWindows(const std::vector<core::MatrixF>& windows, const std::vector<bool>& failed,
                  const FitOptions& options, const std::vector<int>& onset_windows = {});

  const HnsConfig& config() const { return config_; }
  int window() const { return window_; }
  int input_dim() const { return d_; }
  bool fitted() const { return d_ > 0; }
  const TrainStats& stats() const { return stats_; }
  const nn::FloatVector& params() const { return params_; }
  const std::vector<float>& feature_mean() const { return mean_; }
  const std::vector<float>& feature_scale() const { return inv_std_; }
  const nn::SequenceModel& backbone() const { return *backbone_; }
  const nn::Dense& head() const { return *head_; }

  // Versioned file: magic line, JSON header (format version, config, dims, band, checksum),
  // then float32 weights. Load rejects wrong magic / version / dims / size / checksum.
  static constexpr int kFormatVersion = 1;
  void Save(const std::string& path, const std::optional<Band>& band = std::nullopt) const;
  struct Loaded;
  static Loaded Load(const std::string& path);

 private:
  void Build(int input_dim);
  // Training checkpoints (FitOptions::checkpoint): the key fingerprints the fit's data and seed;
  // Resume returns the epochs already done (0 when the file is absent or does not match).
  std::string FitKey(const std::vector<bool>& failed, const std::vector<int>& onsets,
                     const std::vector<nn::Mat>& seqs, uint64_t seed) const;
  void SaveCheckpoint(const std::string& path, const std::string& fit_key, int epochs_done,
                      const nn::AdamW& opt, const std::array<int64_t, 3>& unroll_caps) const;
  int ResumeCheckpoint(const std::string& path, const std::string& fit_key, nn::AdamW& opt,
                       std::array<int64_t, 3>& unroll_caps);
  // runs the backbone + head over a set of window sequences; fills scores [1, cols]
  HnsConfig config_;
  int window_ = 0, d_ = 0;
  std::unique_ptr<nn::SequenceModel> backbone_;
  std::unique_ptr<nn::Dense> head_;
  nn::ParamLayout layout_;
  nn::FloatVector params_;
  std::vector<float> mean_, inv_std_;
  TrainStats stats_;
  friend class Monitor;
};

struct HideAndSeek::Loaded {
  std::unique_ptr<HideAndSeek> detector;
  std::optional<Band> band;
};

nlohmann::json BandToJson(const Band& b);
Band BandFromJson(const nlohmann::json& j);

}  // namespace fdb::detector
