#include "policies/scripted.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace fdb::policies {

namespace {

constexpr int kInstructionDim = 32;
// features: ee pos (3) + gripper (1) + per perceived object pos (3 x 8 max) + phase one-hot
// + subgoal index (1) + intended action (7) + instruction embedding
constexpr int kMaxObjects = 8;
constexpr int kFeatureDim = 3 + 1 + 3 * kMaxObjects + kNumPhases + 1 + 7 + kInstructionDim;

constexpr double kCarryHeight = 0.25;   // above the table top
constexpr double kApproachHeight = 0.10;
constexpr double kReleaseClearance = 0.02;

sim::Action MoveToward(const sim::Observation& obs, const Eigen::Vector3d& target,
                       const Eigen::Matrix3d& rot, double gripper, double gain = 1.0) {
  const Eigen::Vector3d dp = gain * (target - obs.ee_pos) / 0.05;
  const Eigen::AngleAxisd dr(rot * obs.ee_rot.transpose());
  const Eigen::Vector3d rv = dr.axis() * dr.angle() / 0.5;
  sim::Action a;
  // scale the translation as a whole so the direction is kept when clipping
  const double scale = std::max(1.0, dp.cwiseAbs().maxCoeff());
  for (int i = 0; i < 3; ++i) {
    a[i] = dp[i] / scale;
    a[3 + i] = std::clamp(rv[i], -1.0, 1.0);
  }
  a[6] = gripper;
  return a;
}

}  // namespace

const char* PhaseName(Phase p) {
  static const char* kNames[kNumPhases] = {"approach", "descend", "grasp",   "lift", "carry",
                                           "lower",    "release", "retreat", "done"};
  return kNames[static_cast<int>(p)];
}

ScriptedPolicy::ScriptedPolicy(const PolicyConfig& config)
    : embed_dim_(config.embed_dim),
      net_(std::make_unique<EmbeddingNet>(kFeatureDim, config.embed_dim, /*seed=*/0x5c817ed)),
      features_(kFeatureDim) {
  if (config.embed_dim <= 0) throw Error("policy embed_dim must be positive");
}

void ScriptedPolicy::Reset(const sim::Task& task, uint64_t seed) {
  (void)seed;  // the expert is deterministic; the seed only fixes the initial state
  plan_ = task.Plan();
  instruction_ = InstructionEmbedding(task.Instruction(), kInstructionDim);
  have_home_ = false;
  subgoal_ = 0;
  phase_ = plan_.empty() ? Phase::kDone : Phase::kApproach;
  phase_steps_ = 0;
}

void ScriptedPolicy::Advance(Phase next) {
  phase_ = next;
  phase_steps_ = 0;
}

PolicyOutput ScriptedPolicy::Act(const sim::Observation& obs) {
  if (!have_home_) {
    home_rot_ = obs.ee_rot;  // keep the gripper pointing down as it starts
    have_home_ = true;
  }
  sim::Action a = {0, 0, 0, 0, 0, 0, -1};
  if (phase_ != Phase::kDone) {
    const sim::Subgoal& g = plan_[subgoal_];
    const sim::ObjectState& obj = obs.object(g.object);
    const sim::ObjectState& target = obs.targets[subgoal_];
    // successive objects go to different spots along x so the open fingers (which spread
    // along y) clear what is already placed
    place_offset_ = Eigen::Vector3d((subgoal_ % 2 == 0 ? -1.0 : 1.0) * 0.035, 0, 0);
    const Eigen::Vector3d grasp = obj.pos;
    const double carry_z = obs.table_top + kCarryHeight;
    const Eigen::Vector3d above_obj(grasp.x(), grasp.y(), grasp.z() + kApproachHeight);
    // lower until the object's bottom clears the region's floor by kReleaseClearance
    const double region_floor = target.pos.z() - target.half_extent.z();
    const Eigen::Vector3d place_xy = target.pos + place_offset_;
    const Eigen::Vector3d release(place_xy.x(), place_xy.y(),
                                  region_floor + obj.half_extent.z() + kReleaseClearance);
    const double dist_to = [&] {
      switch (phase_) {
        case Phase::kApproach: return (above_obj - obs.ee_pos).norm();
        case Phase::kDescend: return (grasp - obs.ee_pos).norm();
        default: return 0.0;
      }
    }();
    ++phase_steps_;
    switch (phase_) {
      case Phase::kApproach:
        a = MoveToward(obs, above_obj, home_rot_, -1);
        if (dist_to < 0.01 || phase_steps_ > 80) Advance(Phase::kDescend);
        break;
      case Phase::kDescend:
        a = MoveToward(obs, grasp, home_rot_, -1);
        if (dist_to < 0.006 || phase_steps_ > 40) Advance(Phase::kGrasp);
        break;
      case Phase::kGrasp:
        a = MoveToward(obs, grasp, home_rot_, 1);
        if (phase_steps_ >= 8) Advance(Phase::kLift);
        break;
      case Phase::kLift: {
        const Eigen::Vector3d up(obs.ee_pos.x(), obs.ee_pos.y(), carry_z);
        a = MoveToward(obs, up, home_rot_, 1);
        if (std::abs(obs.ee_pos.z() - carry_z) < 0.02 || phase_steps_ > 60) Advance(Phase::kCarry);
        break;
      }
      case Phase::kCarry: {
        const Eigen::Vector3d over(place_xy.x(), place_xy.y(), carry_z);
        a = MoveToward(obs, over, home_rot_, 1);
        if ((over - obs.ee_pos).head<2>().norm() < 0.01 || phase_steps_ > 100) {
          Advance(Phase::kLower);
        }
        break;
      }
      case Phase::kLower: {
        // the grasped object hangs below the tool-centre point by about its half height
        const Eigen::Vector3d down(release.x(), release.y(), release.z());
        a = MoveToward(obs, down, home_rot_, 1);
        if (obs.ee_pos.z() < release.z() + 0.01 || phase_steps_ > 60) Advance(Phase::kRelease);
        break;
      }
      case Phase::kRelease:
        a = MoveToward(obs, obs.ee_pos, home_rot_, -1);
        if (phase_steps_ >= 6) Advance(Phase::kRetreat);
        break;
      case Phase::kRetreat: {
        const Eigen::Vector3d up(obs.ee_pos.x(), obs.ee_pos.y(), carry_z);
        a = MoveToward(obs, up, home_rot_, -1);
        if (obs.ee_pos.z() > carry_z - 0.03 || phase_steps_ > 40) {
          if (++subgoal_ < static_cast<int>(plan_.size())) {
            Advance(Phase::kApproach);
          } else {
            Advance(Phase::kDone);
          }
        }
        break;
      }
      case Phase::kDone:
        break;
    }
  }

  // the embedding sees what the policy perceives and intends
  features_.setZero();
  int k = 0;
  for (int i = 0; i < 3; ++i) features_[k++] = static_cast<float>(obs.ee_pos[i]);
  features_[k++] = static_cast<float>(obs.gripper_opening * 10.0);
  for (int o = 0; o < kMaxObjects; ++o) {
    for (int i = 0; i < 3; ++i) {
      features_[k++] = o < static_cast<int>(obs.objects.size())
                           ? static_cast<float>(obs.objects[o].pos[i]) : 0.0f;
    }
  }
  features_[k + static_cast<int>(phase_)] = 1.0f;
  k += kNumPhases;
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
