// The registry of policies (STYLE.md 2), in its own target (fdb::policy_registry) because it
// spans the scripted expert and competence stand-ins (fdb::policies) and the learned
// behaviour-cloned policies (fdb::learned), which build on fdb::policies.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "policies/policy.h"

namespace fdb::policies {

// Names in order: the scripted expert, the competence stand-ins (openvla, pi0, pi05) and the
// learned stand-ins (openvla-bc, pi0-bc, pi05-bc, and pi05-cube-bc on the xArm's CUBE suite;
// DESIGN.md, docs/policies.md).
std::vector<std::string> PolicyNames();
// Throws fdb::Error naming an unknown policy, a learned policy's missing or bad weights file
// (assets/policies/<name>.policy, or config.weights), and an embed_dim its weights lack.
std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyConfig& config = {});
// The embedding dimension a policy records when none is asked for: scripted 64, the competence
// stand-ins 256, a learned policy 0 (MakePolicy takes its weights' width, 256 when shipped).
int DefaultEmbedDim(const std::string& name);
// The VLA a policy stands in for: "openvla" for openvla-bc, pi0 for pi0-bc, pi05 for pi05-bc
// and pi05-cube-bc; any other name is returned as it is.
std::string StandsFor(const std::string& name);
// Learned policies: the suite they were trained for ("" for the others), and the shipped
// weights file (relative to assets/).
std::string PolicySuite(const std::string& name);
bool IsLearnedPolicy(const std::string& name);
std::string ShippedWeights(const std::string& name);

}  // namespace fdb::policies
