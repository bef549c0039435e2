#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

std::vector<std::unique_ptr<Task>> Tasks() {
  std::vector<std::unique_ptr<Task>> tasks;
  tasks.push_back(MakePutSoupAndSauceInBasket());
  return tasks;
}

}  // namespace fdb::sim::libero10
