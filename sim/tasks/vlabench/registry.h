// The VLABench primitive suite: one plain list, in suite order (STYLE.md 2).
#pragma once

#include <memory>
#include <vector>

#include "sim/task.h"
#include "sim/tasks/vlabench/common.h"

namespace fdb::sim::vlabench {

std::unique_ptr<Task> MakeSelectFruit();          // task 0
std::unique_ptr<Task> MakeSelectToy();            // task 1
std::unique_ptr<Task> MakeSelectBook();           // task 2
std::unique_ptr<Task> MakeSelectDrink();          // task 3
std::unique_ptr<Task> MakeSelectChemistryTube();  // task 4
std::unique_ptr<Task> MakeSelectPoker();          // task 5
std::unique_ptr<Task> MakeSelectMahjong();        // task 6
std::unique_ptr<Task> MakeSelectPainting();       // task 7
std::unique_ptr<Task> MakeAddCondiment();         // task 8
std::unique_ptr<Task> MakeInsertFlower();         // task 9

std::vector<std::unique_ptr<Task>> Tasks();

}  // namespace fdb::sim::vlabench
