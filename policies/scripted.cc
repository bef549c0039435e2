#include "policies/scripted.h"

#include "core/error.h"

namespace fdb::policies {

namespace {

constexpr int kInstructionDim = 32;
constexpr int kMaxObjects = 8;
// features: ee pos (3) + gripper (1) + perceived object positions (3 x kMaxObjects) + skill
// one-hot + phase one-hot + subgoal index (1) + intended action (7) + instruction embedding
constexpr int kFeatureDim =
    3 + 1 + 3 * kMaxObjects + sim::kNumSkills + kMaxPhases + 1 + 7 + kInstructionDim;

}  // namespace

ScriptedPolicy::ScriptedPolicy(const PolicyConfig& config)
    : embed_dim_(config.embed_dim), features_(kFeatureDim) {
  if (config.embed_dim <= 0) throw Error("policy embed_dim must be positive");
  net_ = std::make_unique<EmbeddingNet>(kFeatureDim, config.embed_dim, /*seed=*/0x5c817ed);
}

void ScriptedPolicy::Reset(const sim::Task& task, uint64_t seed) {
  (void)seed;  // the expert is deterministic; the seed only fixes the initial state
  plan_ = task.Plan();
  for (const sim::Subgoal& g : plan_) MakeSkill(g);  // fail early on unknown skills
  instruction_ = InstructionEmbedding(task.Instruction(), kInstructionDim);
  started_ = false;
  subgoal_ = 0;
  skill_.reset();
}

void ScriptedPolicy::StartSubgoal(const sim::Observation& obs) {
  (void)obs;
  context_.subgoal_index = subgoal_;
  skill_ = MakeSkill(plan_[subgoal_]);
  skill_->Start(plan_[subgoal_], context_);
}

PolicyOutput ScriptedPolicy::Act(const sim::Observation& obs) {
  if (!started_) {
    context_.home_rot = obs.ee_rot;  // keep the gripper pointing down as it starts
    started_ = true;
    if (!done()) StartSubgoal(obs);
  }
  sim::Action a = {0, 0, 0, 0, 0, 0, -1};
  if (!done()) {
    a = skill_->Act(obs);
    if (skill_->Done() && ++subgoal_ < static_cast<int>(plan_.size())) StartSubgoal(obs);
  }

  // the embedding sees what the policy perceives and intends
  features_.setZero();
  int k = 0;
  for (int i = 0; i < 3; ++i) features_[k++] = static_cast<float>(obs.ee_pos[i]);
  features_[k++] = static_cast<float>(obs.gripper_opening * 10.0);
  for (int o = 0; o < kMaxObjects; ++o, k += 3) {
    if (o < static_cast<int>(obs.objects.size())) {
      for (int i = 0; i < 3; ++i) features_[k + i] = static_cast<float>(obs.objects[o].pos[i]);
    }
  }
  if (!done()) {
    features_[k + static_cast<int>(plan_[subgoal_].skill)] = 1.0f;
    features_[k + sim::kNumSkills + skill_->Phase()] = 1.0f;
  }
  k += sim::kNumSkills + kMaxPhases;
  features_[k++] = static_cast<float>(subgoal_);
  for (int i = 0; i < 7; ++i) features_[k++] = static_cast<float>(a[i]);
  features_.segment(k, kInstructionDim) = instruction_;
  PolicyOutput out;
  out.action = a;
  out.embedding.resize(embed_dim_);
  net_->Forward(features_, out.embedding.data());
  return out;
}

}  // namespace fdb::policies
