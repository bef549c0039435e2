#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim::vlabench {

std::vector<std::unique_ptr<Task>> Tasks() {
  std::vector<std::unique_ptr<Task>> tasks;
  tasks.push_back(MakeSelectFruit());
  tasks.push_back(MakeSelectToy());
  tasks.push_back(MakeSelectBook());
  tasks.push_back(MakeSelectDrink());
  tasks.push_back(MakeSelectChemistryTube());
  tasks.push_back(MakeSelectPoker());
  tasks.push_back(MakeSelectMahjong());
  tasks.push_back(MakeSelectPainting());
  tasks.push_back(MakeAddCondiment());
  tasks.push_back(MakeInsertFlower());
  return tasks;
}

}  // namespace fdb::sim::vlabench
