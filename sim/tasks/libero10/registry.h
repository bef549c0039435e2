// The LIBERO-10 suite: one plain list, in suite order (STYLE.md 2).
#pragma once

#include <memory>
#include <vector>

#include "sim/task.h"

namespace fdb::sim::libero10 {

std::unique_ptr<Task> MakePutSoupAndSauceInBasket();          // task 0
std::unique_ptr<Task> MakePutCheeseAndButterInBasket();       // task 1
std::unique_ptr<Task> MakeTurnOnStoveAndPutMokaPot();         // task 2
std::unique_ptr<Task> MakePutBowlInDrawerAndClose();          // task 3
std::unique_ptr<Task> MakePutMugsOnPlates();                  // task 4
std::unique_ptr<Task> MakePutBookInCaddy();                   // task 5
std::unique_ptr<Task> MakePutMugOnPlateAndPuddingRight();     // task 6
std::unique_ptr<Task> MakePutSoupAndCheeseInBasket();         // task 7
std::unique_ptr<Task> MakePutBothMokaPotsOnStove();           // task 8
std::unique_ptr<Task> MakePutMugInMicrowaveAndClose();        // task 9

// initial regions of living room 2, shared by tasks 0 and 1
std::vector<Placement> LivingRoom2Placements();

std::vector<std::unique_ptr<Task>> Tasks();

}  // namespace fdb::sim::libero10
