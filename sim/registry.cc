#include "sim/registry.h"

#include "core/error.h"
#include "sim/tasks/libero10/registry.h"

namespace fdb::sim {

std::vector<std::string> Suites() { return {"libero10"}; }

std::vector<std::unique_ptr<Task>> SuiteTasks(const std::string& suite) {
  if (suite == "libero10") return libero10::Tasks();
  throw Error("unknown suite '" + suite + "' (known: libero10)");
}

}  // namespace fdb::sim
