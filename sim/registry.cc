#include "sim/registry.h"

#include "core/error.h"
#include "sim/tasks/libero10/registry.h"
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim {

std::vector<std::string> Suites() { return {"libero10", "vlabench"}; }

std::vector<std::unique_ptr<Task>> SuiteTasks(const std::string& suite) {
  if (suite == "libero10") return libero10::Tasks();
  if (suite == "vlabench") return vlabench::Tasks();
  throw Error("unknown suite '" + suite + "' (known: libero10, vlabench)");
}

}  // namespace fdb::sim
