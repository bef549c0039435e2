// All suites' task registries behind one lookup.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/task.h"

namespace fdb::sim {

std::vector<std::string> Suites();
// The suite's tasks in order; throws fdb::Error naming the suite when it is unknown.
std::vector<std::unique_ptr<Task>> SuiteTasks(const std::string& suite);

}  // namespace fdb::sim
