// The LIBERO-10 suite: one plain list, in suite order (STYLE.md 2).
#pragma once

#include <memory>
#include <vector>

#include "sim/task.h"

namespace fdb::sim::libero10 {

std::unique_ptr<Task> MakePutSoupAndSauceInBasket();  // task 0

std::vector<std::unique_ptr<Task>> Tasks();

}  // namespace fdb::sim::libero10
