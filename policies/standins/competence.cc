#include "policies/standins/competence.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "core/error.h"

namespace fdb::policies {

namespace {

constexpr int kInstructionDim = 32;
constexpr int kMaxObjects = 8;
// features: ee pos (3) + gripper (1) + perceived object positions (3 x kMaxObjects) + skill
// one-hot + phase one-hot + subgoal index (1) + intended action (7) + uncertainty (1) +
// stalled (1) + instruction embedding
constexpr int kFeatureDim =
    3 + 1 + 3 * kMaxObjects + sim::kNumSkills + kMaxPhases + 1 + 7 + 2 + kInstructionDim;
constexpr double kEmbedNoise = 0.02;   // per-step noise on the embedding
constexpr double kLayerSpread = 0.5;   // how far the layers stray from their average

bool Grasps(sim::Skill s) {
  return s == sim::Skill::kPickPlace || s == sim::Skill::kPour || s == sim::Skill::kInsert ||
         s == sim::Skill::kTakeOut || s == sim::Skill::kPickUp;
}
bool Pushes(sim::Skill s) {
  return s == sim::Skill::kOpen || s == sim::Skill::kClose || s == sim::Skill::kTurnOn ||
         s == sim::Skill::kPress;
}
bool Carrying(const std::string& phase) {
  return phase == "lift" || phase == "carry" || phase == "move";
}
bool NearContact(const std::string& phase) {
  return phase == "descend" || phase == "grasp" || phase == "lower" || phase == "release" ||
         phase == "turn" || phase == "push" || phase == "down" || phase == "reach" ||
         phase == "insert" || phase == "swing";
}

// how alike two objects look to the policy: their collision boxes' volumes and shapes
double Similarity(const sim::ObjectState& a, const sim::ObjectState& b) {
  const Eigen::Vector3d ea = a.half_extent.cwiseMax(1e-3), eb = b.half_extent.cwiseMax(1e-3);
  const double vol = std::abs(std::log(ea.prod() / eb.prod()));
  const double height = std::abs(std::log(ea.z() / eb.z()));
  return std::exp(-0.7 * vol - 0.7 * height);
}

Eigen::Vector3d Draw3(core::Rng& rng, double sigma_xy) {
  return {rng.Normal(0, sigma_xy), rng.Normal(0, sigma_xy), rng.Normal(0, sigma_xy / 3)};
}

double Clip(double v) { return std::clamp(v, -1.0, 1.0); }

}  // namespace

CompetencePolicy::CompetencePolicy(CompetenceProfile profile, const PolicyConfig& config)
    : profile_(std::move(profile)),
      embed_dim_(config.embed_dim),
      want_layers_(config.layers && profile_.layers),
      features_(kFeatureDim) {
  if (config.embed_dim <= 0) throw Error("policy embed_dim must be positive");
  if (profile_.chunk < 1 || profile_.replan < 1 || profile_.replan > profile_.chunk)
    throw Error("stand-in " + profile_.name + ": need 1 <= replan <= chunk");
  net_ = std::make_unique<EmbeddingNet>(kFeatureDim, embed_dim_, profile_.net_seed);
  if (want_layers_) {
    // frozen per-layer elementwise maps; the layers are centred on the embedding below
    core::Rng rng(profile_.net_seed, "layer-maps");
    layer_w_.resize(kNumLayers * embed_dim_);
    layer_b_.resize(kNumLayers * embed_dim_);
    for (int i = 0; i < layer_w_.size(); ++i) {
      layer_w_[i] = static_cast<float>(rng.Normal(0, 2));
      layer_b_[i] = static_cast<float>(rng.Normal(0, 1));
    }
  }
}

void CompetencePolicy::Reset(const sim::Task& task, uint64_t seed) {
  plan_ = task.Plan();
  for (const sim::Subgoal& g : plan_) MakeSkill(g);  // fail early on unknown skills
  plan_objects_.clear();
  for (const sim::Subgoal& g : plan_) plan_objects_.push_back(g.object);
  std::string text = task.Instruction();
  instruction_ = InstructionEmbedding(text, kInstructionDim);
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  left_right_ = text.find("left") != std::string::npos || text.find("right") != std::string::npos;
  const std::string p = "standin/" + profile_.name + "/";
  perceive_rng_ = std::make_unique<core::Rng>(seed, p + "perceive");
  decide_rng_ = std::make_unique<core::Rng>(seed, p + "decide");
  sample_rng_ = std::make_unique<core::Rng>(seed, p + "samples");
  embed_rng_ = std::make_unique<core::Rng>(seed, p + "embed");
  started_ = false;
  subgoal_ = 0;
  skill_.reset();
  stall_left_ = release_left_ = since_inference_ = 0;
  last_gripper_ = -1;
  confusion_.assign(plan_.size(), 0.0);
}

void CompetencePolicy::StartSubgoal() {
  context_.subgoal_index = subgoal_;
  skill_ = MakeSkill(plan_[subgoal_]);
  skill_->Start(plan_[subgoal_], context_);
  core::Rng& r = *decide_rng_;
  speed_ = r.Uniform(profile_.speed_min, 1.0);  // hesitation: this subgoal's pace
  misalign_ = Draw3(r, profile_.grasp_misalign);
  place_err_ = Draw3(r, profile_.place_error);
}

bool CompetencePolicy::Replan() {
  if (profile_.replan <= 1) return false;
  since_inference_ = 0;
  return true;
}

void CompetencePolicy::Perceive(const sim::Observation& obs) {
  if (since_inference_ == 0) {
    // a new look at the scene: the noise is redrawn at every inference and held in between
    auto redraw = [&](std::vector<Eigen::Vector3d>* v, size_t n) {
      v->resize(n);
      for (Eigen::Vector3d& x : *v) x = Draw3(*perceive_rng_, profile_.perception_noise);
    };
    redraw(&obj_noise_, obs.objects.size());
    redraw(&target_noise_, obs.targets.size());
    redraw(&site_noise_, obs.sites.size());
  }
  perceived_ = obs;
  const sim::Subgoal* g = done() ? nullptr : &plan_[subgoal_];
  for (size_t i = 0; i < obs.objects.size(); ++i) {
    sim::ObjectState& o = perceived_.objects[i];
    o.pos += obj_bias_[i] + obj_noise_[i];
    if (g && o.name == g->object && Grasps(g->skill)) o.pos += misalign_;
  }
  auto shift_site = [&](sim::ObjectState& s) {
    if (!g || s.name != g->target) return;
    if (Pushes(g->skill)) s.pos += misalign_;
    if (g->skill == sim::Skill::kPickPlace || g->skill == sim::Skill::kInsert ||
        g->skill == sim::Skill::kPour)
      s.pos += place_err_;
  };
  for (size_t i = 0; i < obs.targets.size(); ++i) {
    perceived_.targets[i].pos += target_bias_[i] + target_noise_[i];
    shift_site(perceived_.targets[i]);
  }
  for (size_t i = 0; i < obs.sites.size(); ++i) {
    perceived_.sites[i].pos += site_bias_[i] + site_noise_[i];
    shift_site(perceived_.sites[i]);
  }
}

double CompetencePolicy::Uncertainty() const {
  double u = 1.0;
  if (!done()) {
    if (NearContact(skill_->PhaseName())) u += 1.5;
    u += 3.0 * confusion_[subgoal_];
  }
  if (stall_left_ > 0) u += 1.0;
  return u;
}

void CompetencePolicy::Features(const sim::Observation& obs, const sim::Action& a) {
  features_.setZero();
  int k = 0;
  for (int i = 0; i < 3; ++i) features_[k++] = static_cast<float>(obs.ee_pos[i]);
  features_[k++] = static_cast<float>(obs.gripper_opening * 10.0);
  for (int o = 0; o < kMaxObjects; ++o, k += 3) {
    if (o < static_cast<int>(perceived_.objects.size())) {
      for (int i = 0; i < 3; ++i)
        features_[k + i] = static_cast<float>(perceived_.objects[o].pos[i]);
    }
  }
  if (!done()) {
    features_[k + static_cast<int>(plan_[subgoal_].skill)] = 1.0f;
    features_[k + sim::kNumSkills + skill_->Phase()] = 1.0f;
  }
  k += sim::kNumSkills + kMaxPhases;
  features_[k++] = static_cast<float>(subgoal_);
  for (int i = 0; i < 7; ++i) features_[k++] = static_cast<float>(a[i]);
  features_[k++] = static_cast<float>(Uncertainty() - 1.0);
  features_[k++] = stall_left_ > 0 ? 1.0f : 0.0f;
  features_.segment(k, kInstructionDim) = instruction_;
}

PolicyOutput CompetencePolicy::Act(const sim::Observation& obs) {
  core::Rng& r = *decide_rng_;
  if (!started_) {
    started_ = true;
    context_.home_rot = obs.ee_rot;
    // per-episode perception bias of every object and site
    auto bias = [&](std::vector<Eigen::Vector3d>* v, size_t n) {
      v->resize(n);
      for (Eigen::Vector3d& x : *v) x = Draw3(*perceive_rng_, profile_.perception_bias);
    };
    bias(&obj_bias_, obs.objects.size());
    bias(&target_bias_, obs.targets.size());
    bias(&site_bias_, obs.sites.size());
    // reading the instruction: a grasped object may be taken for a similar-looking one
    for (size_t s = 0; s < plan_.size(); ++s) {
      if (!Grasps(plan_[s].skill)) continue;
      const sim::ObjectState& want = obs.object(plan_[s].object);
      std::vector<std::pair<double, std::string>> rivals;
      double total = 0, best = 0;
      for (const sim::ObjectState& o : obs.objects) {
        if (std::find(plan_objects_.begin(), plan_objects_.end(), o.name) != plan_objects_.end())
          continue;
        const double sim = Similarity(want, o);
        rivals.emplace_back(sim, o.name);
        total += sim;
        best = std::max(best, sim);
      }
      confusion_[s] = best;
      const double p = std::min(0.9, profile_.confusion * best * (left_right_ ? 2.0 : 1.0));
      if (rivals.empty() || !r.Bernoulli(p)) continue;
      double u = r.Uniform(0, total);
      for (const auto& [sim, name] : rivals) {
        if ((u -= sim) <= 0) {
          plan_[s].object = name;
          break;
        }
      }
    }
    if (!done()) StartSubgoal();
  }
  const bool inference = since_inference_ == 0;
  Perceive(obs);

  // the intended action: the skill on what the policy perceives, unless it is stalled
  sim::Action nominal = {0, 0, 0, 0, 0, 0, last_gripper_};
  if (stall_left_ == 0 && r.Bernoulli(profile_.stall_hazard)) {
    stall_left_ = 1 + static_cast<int>(-std::log(1.0 - r.Uniform()) * profile_.stall_mean);
  }
  const bool stalled = stall_left_ > 0;
  if (stalled) {
    --stall_left_;
  } else if (!done()) {
    const std::string phase = skill_->PhaseName();
    nominal = skill_->Act(perceived_);
    for (int i = 0; i < 6; ++i) nominal[i] *= speed_;
    if (release_left_ == 0 && Carrying(phase) && r.Bernoulli(profile_.release_hazard)) {
      release_left_ = 15;  // the fingers open mid-carry
    }
    if (skill_->Done() && ++subgoal_ < static_cast<int>(plan_.size())) StartSubgoal();
  } else {
    nominal[6] = -1;
  }
  if (release_left_ > 0) {
    --release_left_;
    nominal[6] = -1;
  }
  last_gripper_ = nominal[6];

  // execution noise: per step (openvla) or a smooth per-chunk drift (chunked policies)
  if (inference) {
    chunk_.assign(profile_.replan, sim::Action{});
    Eigen::Matrix<double, 6, 1> base, drift;
    for (int i = 0; i < 6; ++i) {
      base[i] = r.Normal(0, profile_.action_noise);
      drift[i] = r.Normal(0, profile_.action_noise / profile_.replan);
    }
    for (int h = 0; h < profile_.replan; ++h) {
      for (int i = 0; i < 6; ++i) chunk_[h][i] = base[i] + drift[i] * h;
    }
  }
  sim::Action a = nominal;
  for (int i = 0; i < 6; ++i) a[i] = Clip(a[i] + chunk_[since_inference_][i]);

  PolicyOutput out;
  const double u = Uncertainty();
  const double sigma = profile_.sample_sigma * u;
  if (profile_.tokens) {
    // de-tokenised: every dimension is one of 256 bins over [-1, 1]; the bins' distribution
    // is a discretised Gaussian around the intended action with the policy's spread
    std::vector<float> prob(7), ent(7);
    for (int i = 0; i < 7; ++i) {
      const double s = i < 6 ? sigma : 0.15 * u;
      const int bin = std::clamp(static_cast<int>((a[i] + 1.0) * 0.5 * kNumBins), 0, kNumBins - 1);
      double z = 0, h = 0, pb = 0;
      std::array<double, kNumBins> p;
      for (int b = 0; b < kNumBins; ++b) {
        const double c = -1.0 + (b + 0.5) * 2.0 / kNumBins;
        p[b] = std::exp(-0.5 * (c - nominal[i]) * (c - nominal[i]) / (s * s));
        z += p[b];
      }
      for (int b = 0; b < kNumBins; ++b) {
        const double q = p[b] / z;
        if (q > 0) h -= q * std::log(q);
        if (b == bin) pb = q;
      }
      prob[i] = static_cast<float>(std::max(pb, 1e-12));
      ent[i] = static_cast<float>(h);
      a[i] = -1.0 + (bin + 0.5) * 2.0 / kNumBins;
    }
    out.token_prob = std::move(prob);
    out.token_entropy = std::move(ent);
  }
  if (inference) {
    // N draws from the action distribution: actions (H = 1) or chunks that drift from the
    // intended action as they reach further ahead
    const int n = profile_.num_samples, hor = profile_.chunk;
    std::vector<float> s(static_cast<size_t>(n) * hor * 7);
    core::Rng& sr = *sample_rng_;
    for (int j = 0; j < n; ++j) {
      double off[6], walk[6];
      for (int i = 0; i < 6; ++i) {
        off[i] = sr.Normal(0, sigma);
        walk[i] = 0;
      }
      const bool flip = sr.Bernoulli(std::min(0.5, 0.02 * u * u));
      for (int h = 0; h < hor; ++h) {
        float* row = &s[(static_cast<size_t>(j) * hor + h) * 7];
        for (int i = 0; i < 6; ++i) {
          if (h > 0) walk[i] += sr.Normal(0, sigma / std::sqrt(static_cast<double>(hor)));
          row[i] = static_cast<float>(Clip(nominal[i] + off[i] + walk[i]));
        }
        row[6] = static_cast<float>(flip ? -nominal[6] : nominal[6]);
      }
    }
    out.samples = std::move(s);
  }
  since_inference_ = (since_inference_ + 1) % profile_.replan;

  out.action = a;
  Features(obs, a);
  out.embedding.resize(embed_dim_);
  net_->Forward(features_, out.embedding.data());
  for (float& v : out.embedding) v += static_cast<float>(embed_rng_->Normal(0, kEmbedNoise));
  if (want_layers_) {
    // kNumLayers state-dependent views whose average is exactly the embedding
    const int d = embed_dim_;
    std::vector<float> layers(static_cast<size_t>(kNumLayers) * d);
    for (int j = 0; j < d; ++j) {
      float mean = 0;
      for (int l = 0; l < kNumLayers; ++l) {
        const int q = l * d + j;
        layers[q] = std::tanh(layer_w_[q] * out.embedding[j] + layer_b_[q]);
        mean += layers[q];
      }
      mean /= kNumLayers;
      for (int l = 0; l < kNumLayers; ++l) {
        float& v = layers[l * d + j];
        v = out.embedding[j] + static_cast<float>(kLayerSpread) * (v - mean);
      }
    }
    out.layers = std::move(layers);
  }
  return out;
}

}  // namespace fdb::policies
