#include "bench/plan.h"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <queue>

#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {

namespace fs = std::filesystem;

std::vector<PlanItem> ReadPlanItems(const std::string& run_dir) {
  const fs::path cache = fs::path(run_dir) / "cache";
  if (!fs::is_directory(cache))
    throw Error("plan: " + cache.string() + " is not a folder (give the --out folder of a paper or eval run)");
  std::vector<PlanItem> items;
  for (const auto& ds : fs::directory_iterator(cache)) {
    if (!ds.is_directory()) continue;
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(ds.path()))
      if (f.is_regular_file() && f.path().extension() == ".json") files.push_back(f.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(core::ReadFile(f.string()));
        if (!j.contains("fit_seconds")) continue;  // not a method entry
        PlanItem it;
        it.dataset = ds.path().filename().string();
        it.label = j.value("label", "");
        it.method = j.value("method", "");
        it.layer = j.value("layer", -1);
        it.split_seed = j.value("split_seed", 0ull);
        it.seconds = j.at("fit_seconds").get<double>() + j.value("score_seconds", 0.0);
        if (!(it.seconds >= 0)) throw Error("negative or NaN seconds");
        items.push_back(it);
      } catch (const std::exception& e) {
        throw Error("plan: " + f.string() + ": " + e.what());
      }
    }
  }
  // the paper's closed-loop stages: each episode is a work item (as under MPI) with the seconds
  // its record keeps, plus the stage's preparation (detector and baseline refits) from its stamp;
  // a stage whose records predate their seconds is one item with the stamp's seconds
  const fs::path loops = fs::path(run_dir) / "closed_loop";
  if (fs::is_directory(loops)) {
    std::vector<fs::path> stages;
    for (const auto& d : fs::directory_iterator(loops))
      if (d.is_directory()) stages.push_back(d.path());
    std::sort(stages.begin(), stages.end());
    for (const fs::path& dir : stages) {
      const std::string dataset = dir.filename().string();
      auto item = [&](const std::string& label, double seconds) {
        if (!(seconds >= 0)) throw Error("negative or NaN seconds");
        PlanItem it;
        it.dataset = dataset;
        it.label = label;
        it.method = "closed-loop";
        it.seconds = seconds;
        return it;
      };
      std::vector<fs::path> records;
      if (fs::is_directory(dir / "episodes"))
        for (const auto& f : fs::directory_iterator(dir / "episodes"))
          if (f.is_regular_file() && f.path().extension() == ".json") records.push_back(f.path());
      std::sort(records.begin(), records.end());
      std::vector<PlanItem> episodes;
      bool timed = !records.empty();
      for (const fs::path& f : records) {
        try {
          const nlohmann::json j = nlohmann::json::parse(core::ReadFile(f.string()));
          if (!j.contains("seconds")) {
            timed = false;
            break;
          }
          episodes.push_back(item("closed loop episode " + std::to_string(j.at("episode").at("id").get<int>()),
                                  j.at("seconds").get<double>()));
        } catch (const std::exception& e) {
          throw Error("plan: " + f.string() + ": " + e.what());
        }
      }
      const fs::path stamp = dir / "paper_stage.json";
      if (!timed && !fs::is_regular_file(stamp)) continue;
      try {
        if (timed) {
          items.insert(items.end(), episodes.begin(), episodes.end());
          if (fs::is_regular_file(stamp)) {
            const nlohmann::json j = nlohmann::json::parse(core::ReadFile(stamp.string()));
            if (j.contains("prepare_seconds"))
              items.push_back(item("closed loop preparation", j.at("prepare_seconds").get<double>()));
          }
        } else {
          const nlohmann::json j = nlohmann::json::parse(core::ReadFile(stamp.string()));
          items.push_back(item("closed loop", j.at("seconds").get<double>()));
        }
      } catch (const std::exception& e) {
        throw Error("plan: " + stamp.string() + ": " + e.what());
      }
    }
  }
  return items;
}

double LptMakespan(std::vector<double> seconds, int nodes) {
  if (nodes < 1) throw Error("plan: --nodes must be >= 1");
  std::sort(seconds.begin(), seconds.end(), std::greater<>());
  std::priority_queue<double, std::vector<double>, std::greater<>> load;  // least-loaded first
  for (int k = 0; k < nodes; ++k) load.push(0.0);
  double makespan = 0;
  for (double s : seconds) {
    const double l = load.top() + s;
    load.pop();
    load.push(l);
    makespan = std::max(makespan, l);
  }
  return makespan;
}

Plan MakePlan(const std::vector<PlanItem>& items, const std::vector<int>& nodes) {
  Plan p;
  p.items = int(items.size());
  std::vector<double> seconds;
  for (const PlanItem& it : items) {
    seconds.push_back(it.seconds);
    p.total += it.seconds;
    if (it.seconds > p.longest.seconds) p.longest = it;
  }
  for (int k : nodes) p.rows.push_back({k, LptMakespan(seconds, k), std::max(p.longest.seconds, p.total / k)});
  return p;
}

}  // namespace fdb::bench
