// All suites' task registries behind one lookup.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/environment.h"
#include "sim/init_states.h"
#include "sim/scene.h"
#include "sim/task.h"

namespace fdb::sim {

std::vector<std::string> Suites();
// The suite's tasks in order; throws fdb::Error naming the suite when it is unknown.
std::vector<std::unique_ptr<Task>> SuiteTasks(const std::string& suite);

// An environment for the task on its engine (Task::Engine()): a sim::Env over `scene` (the
// task's, loaded once and shared read-only) for MuJoCo tasks, an XArmEnv for Bullet ones
// (scene unused). `task` and `scene` must outlive it.
std::unique_ptr<Environment> MakeEnvironment(const Task& task, const Scene* scene);
// One initial state per seed, exactly as the task's environment samples it (sim/init_states.h).
InitStates SampleTaskInitStates(const Task& task, const std::vector<uint64_t>& seeds);
// The task's MuJoCo scene, or null for a task on another engine.
std::unique_ptr<Scene> MakeScene(const Task& task);

}  // namespace fdb::sim
