#include "bench/score_files.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/files.h"
#include "core/npy.h"
#include "detector/scorer.h"

namespace fdb::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// the episodes every split calibrates or evaluates on (indices into `episodes`)
std::set<int> Needed(const std::vector<Split>& splits) {
  std::set<int> need;
  for (const Split& s : splits)
    for (const auto* v : {&s.calib, &s.eval_seen, &s.eval_unseen}) need.insert(v->begin(), v->end());
  return need;
}

ScoreSet MakeSet(const OutsideMethod& m, const Split& split, std::vector<std::vector<float>> curves) {
  ScoreSet s;
  s.label = m.name;
  s.method = "outside";
  s.config = {{"scores", m.path}};
  s.split_seed = split.seed;
  s.window = m.window;
  s.curves = std::move(curves);
  return s;
}

// `curves` has one curve of ceil(length / window) finite scores for each episode in `need`
// (indices), and such a curve or none for the others
void CheckCurves(const std::vector<std::vector<float>>& curves, int window, const std::set<int>& need,
                 const std::vector<const core::Episode*>& episodes, const std::string& where) {
  if (curves.size() != episodes.size())
    throw Error(where + ": " + std::to_string(curves.size()) + " curves, the dataset has " +
                std::to_string(episodes.size()) + " episodes");
  for (size_t i = 0; i < episodes.size(); ++i) {
    const int id = episodes[i]->id;
    if (curves[i].empty()) {
      if (need.count(int(i))) throw Error(where + ": episode " + std::to_string(id) + " has no scores (the protocol evaluates it)");
      continue;
    }
    const int want = detector::NumWindows(episodes[i]->length, window);
    if (int(curves[i].size()) != want)
      throw Error(where + ": episode " + std::to_string(id) + ": " + std::to_string(curves[i].size()) +
                  " windows given, expected " + std::to_string(want) + " (length " + std::to_string(episodes[i]->length) +
                  ", window " + std::to_string(window) + " steps)");
    for (float v : curves[i])
      if (!std::isfinite(v)) throw Error(where + ": episode " + std::to_string(id) + ": a score is not finite");
  }
}

OutsideMethod LoadCsv(const std::string& path, const std::vector<const core::Episode*>& episodes,
                      const std::vector<Split>& splits, int default_window) {
  OutsideMethod m;
  m.path = path;
  m.name = fs::path(path).stem().string();
  m.window = default_window;
  std::map<int, size_t> index_of;  // episode id -> index
  for (size_t i = 0; i < episodes.size(); ++i) index_of[episodes[i]->id] = i;
  std::map<size_t, std::map<int, float>> values;  // episode index -> window -> score
  std::istringstream in(core::ReadFile(path));
  std::string line;
  int number = 0;
  bool rows_started = false;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = path + ":" + std::to_string(number);
    const std::string t = Trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      if (rows_started) throw Error(where + ": a '#' line after the first row");
      std::istringstream fields(t.substr(1));
      std::string field;
      while (std::getline(fields, field, ',')) {
        const size_t colon = field.find(':');
        if (colon == std::string::npos) throw Error(where + ": '" + Trim(field) + "' is not 'key: value'");
        const std::string key = Trim(field.substr(0, colon)), value = Trim(field.substr(colon + 1));
        if (key == "method") {
          if (value.empty()) throw Error(where + ": method: empty name");
          m.name = value;
        } else if (key == "window") {
          size_t used = 0;
          int w = 0;
          try {
            w = std::stoi(value, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (used != value.size() || w < 1) throw Error(where + ": window: '" + value + "' is not a positive integer");
          m.window = w;
        } else {
          throw Error(where + ": unknown key '" + key + "' (method, window)");
        }
      }
      continue;
    }
    if (!rows_started && t == "episode_id,window,score") {
      rows_started = true;
      continue;
    }
    rows_started = true;
    std::istringstream cells(t);
    std::string a, b, c, extra;
    if (!std::getline(cells, a, ',') || !std::getline(cells, b, ',') || !std::getline(cells, c, ',') ||
        std::getline(cells, extra, ','))
      throw Error(where + ": expected three fields episode_id,window,score, got '" + t + "'");
    long id = 0, window = 0;
    double score = 0;
    try {
      size_t ua = 0, ub = 0, uc = 0;
      id = std::stol(Trim(a), &ua);
      window = std::stol(Trim(b), &ub);
      score = std::stod(Trim(c), &uc);
      if (ua != Trim(a).size() || ub != Trim(b).size() || uc != Trim(c).size()) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw Error(where + ": cannot read '" + t + "' as episode_id,window,score");
    }
    if (!std::isfinite(score)) throw Error(where + ": episode " + std::to_string(id) + ": score is not finite");
    const auto it = index_of.find(int(id));
    if (it == index_of.end()) throw Error(where + ": episode " + std::to_string(id) + " is not in the dataset");
    if (window < 0) throw Error(where + ": episode " + std::to_string(id) + ": negative window");
    if (!values[it->second].emplace(int(window), float(score)).second)
      throw Error(where + ": episode " + std::to_string(id) + ": window " + std::to_string(window) + " given twice");
  }
  std::vector<std::vector<float>> curves(episodes.size());
  for (const auto& [i, w] : values) {
    const int want = detector::NumWindows(episodes[i]->length, m.window);
    if (int(w.size()) != want || w.begin()->first != 0 || w.rbegin()->first != want - 1)
      throw Error(path + ": episode " + std::to_string(episodes[i]->id) + ": " + std::to_string(w.size()) +
                  " windows given, expected windows 0.." + std::to_string(want - 1) + " (length " +
                  std::to_string(episodes[i]->length) + ", window " + std::to_string(m.window) + " steps)");
    for (const auto& [k, v] : w) curves[i].push_back(v);
  }
  CheckCurves(curves, m.window, Needed(splits), episodes, path);
  for (const Split& s : splits) m.sets.push_back(MakeSet(m, s, curves));
  return m;
}

std::vector<int> Ints(const json& j, const std::string& where) {
  if (!j.is_array()) throw Error(where + ": not an array");
  std::vector<int> v;
  for (const json& x : j) {
    if (!x.is_number_integer()) throw Error(where + ": not an integer array");
    v.push_back(x.get<int>());
  }
  return v;
}

OutsideMethod LoadExport(const std::string& path, const std::vector<const core::Episode*>& episodes,
                         const std::vector<Split>& splits) {
  const fs::path file(path);
  const std::string seed_dir = file.parent_path().filename().string();
  if (seed_dir.rfind("seed", 0) != 0)
    throw Error(path + ": a score export lies in a seed<k> folder (RUN/scores/<dataset>/seed<k>/<method>.json)");
  OutsideMethod m;
  m.path = path;
  for (const Split& split : splits) {
    const fs::path p = file.parent_path().parent_path() / ("seed" + std::to_string(split.seed)) / file.filename();
    const std::string f = p.string();
    if (!fs::exists(p)) throw Error(f + ": missing: the run evaluates split seed " + std::to_string(split.seed));
    json j;
    try {
      j = json::parse(core::ReadFile(f));
    } catch (const json::exception& e) {
      throw Error(f + ": not JSON: " + e.what());
    }
    try {
      if (j.value("format", "") != "fdbench-scores" || j.value("version", 0) != 1)
        throw Error(f + ": format: not an fdbench-scores version 1 file");
      const int window = j.at("window").get<int>();
      if (window < 1) throw Error(f + ": window: must be >= 1");
      if (m.window != 0 && window != m.window) throw Error(f + ": window: " + std::to_string(window) + ", other seeds " + std::to_string(m.window));
      m.window = window;
      m.name = j.value("label", j.value("method", file.stem().string()));
      const json& jeps = j.at("episodes");
      if (!jeps.is_array() || jeps.size() != episodes.size())
        throw Error(f + ": episodes: " + std::to_string(jeps.is_array() ? jeps.size() : 0) + " entries, the dataset has " +
                    std::to_string(episodes.size()));
      if (j.at("split").at("seed").get<uint64_t>() != split.seed)
        throw Error(f + ": split.seed: not " + std::to_string(split.seed));
      const json& rows = j.at("rows");
      const std::pair<const char*, const std::vector<int>*> parts[] = {
          {"train", &split.train}, {"calib", &split.calib}, {"eval_seen", &split.eval_seen}, {"eval_unseen", &split.eval_unseen}};
      for (const auto& [name, want] : parts)
        if (Ints(rows.at(name), f + ": rows." + name) != *want)
          throw Error(f + ": rows." + std::string(name) + ": another split than this run's (seed " + std::to_string(split.seed) + ")");
      const core::NpyArray a = core::ReadNpy((p.parent_path() / j.at("curves_file").get<std::string>()).string());
      if (a.dtype != core::NpyDtype::kFloat32 || a.shape.size() != 2 || a.shape[0] != int64_t(episodes.size()))
        throw Error(f + ": curves_file: expected float32 [" + std::to_string(episodes.size()) + ", N]");
      std::vector<std::vector<float>> curves(episodes.size());
      for (size_t i = 0; i < episodes.size(); ++i) {
        const json& je = jeps[i];
        const int id = je.at("id").get<int>();
        if (id != episodes[i]->id)
          throw Error(f + ": episodes[" + std::to_string(i) + "]: id " + std::to_string(id) + ", the dataset's is " +
                      std::to_string(episodes[i]->id));
        const int n = je.at("windows").get<int>();
        if (n != detector::NumWindows(episodes[i]->length, window) || n > a.shape[1])
          throw Error(f + ": episode " + std::to_string(id) + ": " + std::to_string(n) + " windows, expected " +
                      std::to_string(detector::NumWindows(episodes[i]->length, window)));
        const float* row = a.f32.data() + i * size_t(a.shape[1]);
        for (int k = 0; k < n; ++k) {
          if (!std::isfinite(row[k])) throw Error(f + ": episode " + std::to_string(id) + ": a score is not finite");
          curves[i].push_back(row[k]);
        }
      }
      m.sets.push_back(MakeSet(m, split, std::move(curves)));
    } catch (const json::exception& e) {
      throw Error(f + ": " + e.what());
    }
  }
  return m;
}

}  // namespace

OutsideMethod LoadOutsideScores(const std::string& path, const std::vector<const core::Episode*>& episodes,
                                const std::vector<Split>& splits, int default_window) {
  if (splits.empty()) throw Error(path + ": no splits to evaluate on");
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".csv") return LoadCsv(path, episodes, splits, default_window);
  if (ext == ".json") return LoadExport(path, episodes, splits);
  throw Error(path + ": a score file is a .csv (episode_id,window,score) or an fdbench score export (.json)");
}

OutsideMethod OutsideFromCurves(const std::string& name, int window,
                                const std::vector<std::vector<std::vector<float>>>& curves,
                                const std::vector<const core::Episode*>& episodes, const std::vector<Split>& splits,
                                const std::string& where) {
  if (splits.empty()) throw Error(where + ": no splits to evaluate on");
  if (name.empty()) throw Error(where + ": empty method name");
  if (window < 1) throw Error(where + ": window " + std::to_string(window) + ": must be >= 1");
  if (curves.size() != 1 && curves.size() != splits.size())
    throw Error(where + ": curves for " + std::to_string(curves.size()) + " split seeds, the protocol has " +
                std::to_string(splits.size()) + " (give one list for all, or one per split seed)");
  OutsideMethod m;
  m.name = name;
  m.path = where;
  m.window = window;
  if (curves.size() == 1) CheckCurves(curves[0], window, Needed(splits), episodes, where);
  for (size_t k = 0; k < curves.size() && curves.size() > 1; ++k)
    CheckCurves(curves[k], window, Needed({splits[k]}), episodes, where + " (split seed " + std::to_string(splits[k].seed) + ")");
  for (size_t k = 0; k < splits.size(); ++k) m.sets.push_back(MakeSet(m, splits[k], curves[curves.size() == 1 ? 0 : k]));
  return m;
}

}  // namespace fdb::bench
