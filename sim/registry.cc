#include "sim/registry.h"

#include "core/error.h"
#include "sim/bullet/spec_task.h"
#include "sim/env.h"
#include "sim/tasks/libero10/registry.h"
#include "sim/tasks/vlabench/registry.h"

namespace fdb::sim {

std::vector<std::string> Suites() { return {"libero10", "vlabench", "cube", "kitchen", "cube-mujoco"}; }

std::vector<std::unique_ptr<Task>> SuiteTasks(const std::string& suite) {
  if (suite == "libero10") return libero10::Tasks();
  if (suite == "vlabench") return vlabench::Tasks();
  if (suite == "cube" || suite == "kitchen") {
    std::vector<std::unique_ptr<Task>> tasks;
    for (auto& t : suite == "cube" ? bullet::CubeTasks() : bullet::KitchenTasks()) tasks.push_back(std::move(t));
    return tasks;
  }
  if (suite == "cube-mujoco") return bullet::CubeMujocoTasks();  // the engine shift: CUBE on MuJoCo
  throw Error("unknown suite '" + suite + "' (known: libero10, vlabench, cube, kitchen, cube-mujoco)");
}

std::unique_ptr<Environment> MakeEnvironment(const Task& task, const Scene* scene) {
  if (const auto* xarm = dynamic_cast<const bullet::XArmTask*>(&task)) return std::make_unique<bullet::XArmEnv>(*xarm);
  if (task.Engine() != "mujoco") throw Error("task " + task.Name() + ": unknown engine '" + task.Engine() + "'");
  if (scene == nullptr || &scene->task() != &task)
    throw Error("task " + task.Name() + ": a MuJoCo environment needs the task's scene");
  return std::make_unique<Env>(*scene);
}

InitStates SampleTaskInitStates(const Task& task, const std::vector<uint64_t>& seeds) {
  if (const auto* xarm = dynamic_cast<const bullet::XArmTask*>(&task)) return bullet::SampleXArmInitStates(*xarm, seeds);
  return SampleInitStates(Scene(task), seeds);
}

std::unique_ptr<Scene> MakeScene(const Task& task) {
  return task.Engine() == "mujoco" ? std::make_unique<Scene>(task) : nullptr;
}

}  // namespace fdb::sim
