#include "sim/tasks/libero10/registry.h"

namespace fdb::sim::libero10 {

std::vector<std::unique_ptr<Task>> Tasks() {
  std::vector<std::unique_ptr<Task>> tasks;
  tasks.push_back(MakePutSoupAndSauceInBasket());
  tasks.push_back(MakePutCheeseAndButterInBasket());
  tasks.push_back(MakeTurnOnStoveAndPutMokaPot());
  tasks.push_back(MakePutBowlInDrawerAndClose());
  tasks.push_back(MakePutMugsOnPlates());
  tasks.push_back(MakePutBookInCaddy());
  tasks.push_back(MakePutMugOnPlateAndPuddingRight());
  tasks.push_back(MakePutSoupAndCheeseInBasket());
  tasks.push_back(MakePutBothMokaPotsOnStove());
  tasks.push_back(MakePutMugInMicrowaveAndClose());
  return tasks;
}

}  // namespace fdb::sim::libero10
