#include "policies/registry.h"

#include <filesystem>

#include "core/error.h"
#include "policies/learned/learned_policy.h"
#include "policies/scripted.h"
#include "policies/standins/competence.h"
#include "sim/world.h"

namespace fdb::policies {

namespace {

struct Learned {
  const char* name;
  const char* arch;
  const char* suite;
  const char* stands_for;  // the VLA
};
// the learned stand-ins of OpenVLA (LIBERO-10), pi0 (LIBERO-10) and pi0.5 (VLABench), and pi0.5
// on the xArm's CUBE suite (the paper's real-robot setting: Table 3)
constexpr Learned kLearned[] = {
    {"openvla-bc", "openvla", "libero10", "openvla"},
    {"pi0-bc", "flow", "libero10", "pi0"},
    {"pi05-bc", "flow", "vlabench", "pi05"},
    {"pi05-cube-bc", "flow", "cube", "pi05"},
};

const Learned* FindLearned(const std::string& name) {
  for (const Learned& l : kLearned)
    if (name == l.name) return &l;
  return nullptr;
}

std::string Known() {
  std::string s;
  for (const std::string& n : PolicyNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

std::vector<std::string> PolicyNames() {
  std::vector<std::string> names = {"scripted", "openvla", "pi0", "pi05"};
  for (const Learned& l : kLearned) names.push_back(l.name);
  return names;
}

int DefaultEmbedDim(const std::string& name) {
  if (IsLearnedPolicy(name)) return 0;  // MakePolicy takes the weights' width
  return name == "scripted" ? 64 : 256;
}

std::string StandsFor(const std::string& name) {
  const Learned* l = FindLearned(name);
  return l ? l->stands_for : name;
}

bool IsLearnedPolicy(const std::string& name) { return FindLearned(name) != nullptr; }

std::string PolicySuite(const std::string& name) {
  const Learned* l = FindLearned(name);
  return l ? l->suite : "";
}

std::string ShippedWeights(const std::string& name) { return "policies/" + name + ".policy"; }

std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyConfig& config) {
  if (name == "scripted") return std::make_unique<ScriptedPolicy>(config);
  if (name == "openvla") return MakeOpenVla(config);
  if (name == "pi0") return MakePi0(config);
  if (name == "pi05") return MakePi05(config);
  const Learned* l = FindLearned(name);
  if (!l) throw Error("unknown policy '" + name + "' (known: " + Known() + ")");
  std::string path = config.weights;
  if (path.empty()) {
    const std::filesystem::path shipped = std::filesystem::path(sim::AssetsDir()) / ShippedWeights(name);
    if (!std::filesystem::exists(shipped))
      throw Error("policy " + name + ": its weights " + shipped.string() +
                  " are missing (scripts/train-policies.sh trains them; see docs/learned-policies.md)");
    path = shipped.string();
  }
  learned::LearnedPolicyOptions options;
  options.layers = config.layers;
  auto p = learned::LearnedPolicy::FromFile(name, path, options, l->arch);
  if (p->file().suite != l->suite)
    throw Error("policy " + name + ": " + path + " was trained on suite '" + p->file().suite + "', not '" +
                l->suite + "'");
  if (config.embed_dim != 0 && config.embed_dim != p->EmbedDim())
    throw Error("policy " + name + ": " + path + " has width " + std::to_string(p->EmbedDim()) +
                ", so its embeddings have that dimension, not " + std::to_string(config.embed_dim) +
                " (train a policy file with fdbench train-policy --width " + std::to_string(config.embed_dim) +
                " and pass it with --policy-file)");
  return p;
}

}  // namespace fdb::policies
