#include "core/error.h"
#include "policies/policy.h"
#include "policies/scripted.h"
#include "policies/standins/competence.h"

namespace fdb::policies {

std::vector<std::string> PolicyNames() { return {"scripted", "openvla", "pi0", "pi05"}; }

int DefaultEmbedDim(const std::string& name) { return name == "scripted" ? 64 : 256; }

std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyConfig& config) {
  if (name == "scripted") return std::make_unique<ScriptedPolicy>(config);
  if (name == "openvla") return MakeOpenVla(config);
  if (name == "pi0") return MakePi0(config);
  if (name == "pi05") return MakePi05(config);
  throw Error("unknown policy '" + name + "' (known: scripted, openvla, pi0, pi05)");
}

}  // namespace fdb::policies
