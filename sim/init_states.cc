#include "sim/init_states.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/files.h"
#include "core/random.h"
#include "sim/env.h"
#include "sim/world.h"

namespace fdb::sim {

namespace {
constexpr int kFormatVersion = 1;
}

std::string InitStatesFile(const Task& task) {
  return "init_states/" + task.Suite() + "/" + task.Name() + ".json";
}

std::optional<InitStates> LoadInitStates(const Scene& scene) {
  const std::string path = AssetsDir() + "/" + InitStatesFile(scene.task());
  if (!std::filesystem::exists(path)) return std::nullopt;
  return InitStatesFromJson(core::ReadFile(path), scene, path);
}

InitStates InitStatesFromJson(const std::string& text, const Scene& scene, const std::string& name) {
  return InitStatesFromJson(text, scene.task(), scene.model()->nq, scene.model()->nu, name);
}

InitStates InitStatesFromJson(const std::string& text, const Task& task, int nq, int nu, const std::string& name) {
  auto fail = [&](const std::string& why) -> void { throw Error("initial states " + name + ": " + why); };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("corrupt JSON: ") + e.what());
  }
  InitStates s;
  try {
    if (j.at("format_version").get<int>() != kFormatVersion)
      fail("format_version " + j.at("format_version").dump() + ", this build reads " + std::to_string(kFormatVersion));
    if (j.at("suite").get<std::string>() != task.Suite() || j.at("task").get<std::string>() != task.Name())
      fail("holds " + j.at("suite").get<std::string>() + "/" + j.at("task").get<std::string>() + ", expected " +
           task.Suite() + "/" + task.Name());
    s.seed = j.at("seed").get<uint64_t>();
    s.nq = j.at("nq").get<int>();
    if (s.nq != nq)
      fail("nq " + std::to_string(s.nq) + " but the scene's model has " + std::to_string(nq) +
           " (regenerate with `fdbench init-states`)");
    s.nu = j.at("nu").get<int>();
    if (s.nu != nu) fail("nu " + std::to_string(s.nu) + " but the scene's model has " + std::to_string(nu));
    s.qpos = j.at("qpos").get<std::vector<std::vector<double>>>();
    s.ctrl = j.at("ctrl").get<std::vector<std::vector<double>>>();
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("bad field: ") + e.what());
  }
  if (s.qpos.empty()) fail("no states");
  if (s.ctrl.size() != s.qpos.size())
    fail(std::to_string(s.qpos.size()) + " qpos but " + std::to_string(s.ctrl.size()) + " ctrl vectors");
  for (size_t k = 0; k < s.qpos.size(); ++k) {
    if (static_cast<int>(s.qpos[k].size()) != s.nq || static_cast<int>(s.ctrl[k].size()) != s.nu)
      fail("state " + std::to_string(k) + " has " + std::to_string(s.qpos[k].size()) + " qpos and " +
           std::to_string(s.ctrl[k].size()) + " ctrl values, expected nq = " + std::to_string(s.nq) +
           ", nu = " + std::to_string(s.nu));
    for (const auto* v : {&s.qpos[k], &s.ctrl[k]})
      for (double x : *v)
        if (!std::isfinite(x)) fail("state " + std::to_string(k) + " has a non-finite value");
  }
  return s;
}

std::string InitStatesToJson(const InitStates& s, const Task& task) {
  nlohmann::json j = {{"format_version", kFormatVersion}, {"suite", task.Suite()}, {"task", task.Name()},
                      {"seed", s.seed}, {"nq", s.nq}, {"nu", s.nu}, {"count", s.count()},
                      {"qpos", s.qpos}, {"ctrl", s.ctrl}};
  return j.dump() + "\n";
}

InitStates SampleInitStates(const Scene& scene, const std::vector<uint64_t>& seeds) {
  const mjModel* m = scene.model();
  DataPtr d = MakeData(m);
  InitStates s;
  s.nq = m->nq;
  s.nu = m->nu;
  for (uint64_t seed : seeds) {
    core::Rng rng = InitStateRng(scene.task(), seed);
    SampleInitialState(scene, d.get(), rng);
    s.qpos.emplace_back(d->qpos, d->qpos + m->nq);
    s.ctrl.emplace_back(d->ctrl, d->ctrl + m->nu);
  }
  return s;
}

void ApplyInitState(const Scene& scene, mjData* d, const InitStates& states, int k) {
  const mjModel* m = scene.model();
  FDB_CHECK(k >= 0 && k < states.count() && states.nq == m->nq && states.nu == m->nu);
  mj_resetData(m, d);
  mju_copy(d->qpos, states.qpos[static_cast<size_t>(k)].data(), m->nq);
  mju_copy(d->ctrl, states.ctrl[static_cast<size_t>(k)].data(), m->nu);
  mj_forward(m, d);
}

}  // namespace fdb::sim
