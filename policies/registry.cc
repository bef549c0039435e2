#include "core/error.h"
#include "policies/policy.h"
#include "policies/scripted.h"

namespace fdb::policies {

std::vector<std::string> PolicyNames() { return {"scripted"}; }

std::unique_ptr<Policy> MakePolicy(const std::string& name, const PolicyConfig& config) {
  if (name == "scripted") return std::make_unique<ScriptedPolicy>(config);
  throw Error("unknown policy '" + name + "' (known: scripted)");
}

}  // namespace fdb::policies
