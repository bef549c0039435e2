#include "bench/export_hdf5.h"

#include <hdf5.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"

namespace fdb::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// an HDF5 handle closed by `close` when the scope ends
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw Error(what);
  }
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

struct Writer {
  std::string file;  // for the errors

  Handle Group(hid_t loc, const std::string& name) const {
    return Handle(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                  file + ": HDF5: cannot create group " + name);
  }
  void Data(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims,
            const void* data) const {
    Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose,
                 file + ": HDF5: cannot make the dataspace of " + name);
    Handle set(H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
               H5Dclose, file + ": HDF5: cannot create dataset " + name);
    if (H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw Error(file + ": HDF5: cannot write dataset " + name + " (disk full?)");
  }
  void Doubles(hid_t loc, const std::string& name, const std::vector<double>& v, hsize_t cols) const {
    Data(loc, name, H5T_NATIVE_DOUBLE, {hsize_t(v.size()) / cols, cols}, v.data());
  }
  void Text(hid_t loc, const std::string& name, const std::string& value) const {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose, file + ": HDF5: string type");
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose, file + ": HDF5: scalar space");
    Handle attr(H5Acreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                file + ": HDF5: cannot create attribute " + name);
    const char* p = value.c_str();
    if (H5Awrite(attr.get(), type.get(), &p) < 0) throw Error(file + ": HDF5: cannot write attribute " + name);
  }
  void Int(hid_t loc, const std::string& name, long long value) const {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose, file + ": HDF5: scalar space");
    Handle attr(H5Acreate2(loc, name.c_str(), H5T_NATIVE_LLONG, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                file + ": HDF5: cannot create attribute " + name);
    if (H5Awrite(attr.get(), H5T_NATIVE_LLONG, &value) < 0) throw Error(file + ": HDF5: cannot write attribute " + name);
  }
};

// the LIBERO names of fdbench's cameras
std::string CameraKey(const std::string& camera) { return camera + "_rgb"; }

void WriteDemo(const Writer& w, hid_t data, int index, const core::Dataset& ds, const core::EpisodeMeta& m) {
  const core::Episode e = core::LoadEpisode(ds, m);
  const hsize_t T = hsize_t(e.length);
  Handle demo = w.Group(data, "demo_" + std::to_string(index));
  std::string task_name, instruction = e.instruction;
  for (const core::TaskInfo& t : ds.info.tasks)
    if (t.id == e.task) {
      task_name = t.name;
      if (instruction.empty()) instruction = t.instruction;
    }
  w.Int(demo.get(), "num_samples", e.length);
  w.Int(demo.get(), "episode_id", e.id);
  w.Int(demo.get(), "task", e.task);
  w.Text(demo.get(), "task_name", task_name);
  w.Text(demo.get(), "language_instruction", instruction);
  w.Int(demo.get(), "success", e.success ? 1 : 0);
  w.Text(demo.get(), "failure_type", core::FailureTypeName(e.failure_type));
  w.Int(demo.get(), "onset_step", e.onset_step ? *e.onset_step : -1);
  w.Text(demo.get(), "seed", std::to_string(e.seed));

  const hsize_t A = hsize_t(e.actions.cols());
  std::vector<double> actions(e.actions.data(), e.actions.data() + e.actions.size());
  w.Doubles(demo.get(), "actions", actions, A);
  std::vector<uint8_t> dones(T, 0), rewards(T, 0);
  if (T > 0) {
    dones.back() = 1;
    rewards.back() = e.success ? 1 : 0;
  }
  w.Data(demo.get(), "dones", H5T_NATIVE_UINT8, {T}, dones.data());
  w.Data(demo.get(), "rewards", H5T_NATIVE_UINT8, {T}, rewards.data());

  Handle obs = w.Group(demo.get(), "obs");
  if (e.proprio && e.proprio->cols() >= 10) {
    // sim::Proprio: position (3), the rotation's first two columns (6), gripper opening (1)
    std::vector<double> pos, ori, states, gripper, robot;
    for (hsize_t t = 0; t < T; ++t) {
      const float* p = e.proprio->row(Eigen::Index(t)).data();
      const Eigen::Vector3d c0(p[3], p[4], p[5]), c1(p[6], p[7], p[8]);
      Eigen::Matrix3d r;
      r.col(0) = c0.normalized();
      r.col(1) = c1.normalized();
      r.col(2) = r.col(0).cross(r.col(1));
      const Eigen::Quaterniond q = Eigen::Quaterniond(r).normalized();
      const Eigen::AngleAxisd aa(q);
      const Eigen::Vector3d rot = aa.axis() * aa.angle();
      const double half = 0.5 * p[9];
      for (int k = 0; k < 3; ++k) pos.push_back(p[k]);
      for (int k = 0; k < 3; ++k) ori.push_back(rot[k]);
      for (int k = 0; k < 3; ++k) states.push_back(p[k]);
      for (int k = 0; k < 3; ++k) states.push_back(rot[k]);
      gripper.push_back(half);
      gripper.push_back(-half);
      robot.insert(robot.end(), {half, -half, double(p[0]), double(p[1]), double(p[2]), q.x(), q.y(), q.z(), q.w()});
    }
    w.Doubles(obs.get(), "ee_pos", pos, 3);
    w.Doubles(obs.get(), "ee_ori", ori, 3);
    w.Doubles(obs.get(), "ee_states", states, 6);
    w.Doubles(obs.get(), "gripper_states", gripper, 2);
    w.Doubles(demo.get(), "robot_states", robot, 9);
  }
  if (e.images) {
    const auto& sh = e.images->shape;  // [T, V, H, W, 3]
    const size_t frame = size_t(sh[2] * sh[3] * sh[4]);
    for (int64_t v = 0; v < sh[1]; ++v) {
      std::vector<uint8_t> camera(size_t(T) * frame);
      for (hsize_t t = 0; t < T; ++t)
        std::copy_n(e.images->data.data() + (size_t(t) * size_t(sh[1]) + size_t(v)) * frame, frame,
                    camera.data() + size_t(t) * frame);
      w.Data(obs.get(), CameraKey(ds.info.cameras[size_t(v)]), H5T_NATIVE_UINT8,
             {T, hsize_t(sh[2]), hsize_t(sh[3]), hsize_t(sh[4])}, camera.data());
    }
  }
}

}  // namespace

ExportSummary ExportDataset(const ExportConfig& config) {
  if (config.format != "libero-hdf5")
    throw Error("export: --format '" + config.format + "' is not known (libero-hdf5)");
  if (config.out.empty()) throw Error("export: the output file is required");
  const core::Dataset ds = core::OpenDataset(config.dataset);
  for (int t : config.tasks)
    if (std::none_of(ds.info.tasks.begin(), ds.info.tasks.end(), [&](const core::TaskInfo& i) { return i.id == t; }))
      throw Error("export: " + config.dataset + " has no task " + std::to_string(t));
  std::vector<const core::EpisodeMeta*> chosen;
  for (const core::EpisodeMeta& m : ds.metas) {
    if (!config.tasks.empty() && std::find(config.tasks.begin(), config.tasks.end(), m.task) == config.tasks.end()) continue;
    if (config.successes_only && !m.success) continue;
    chosen.push_back(&m);
  }
  if (chosen.empty()) throw Error("export: " + config.dataset + ": no episode to export with these options");

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become fdb::Error, not stderr dumps
  const fs::path out(config.out);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  const std::string tmp = config.out + ".tmp-" + core::TempSuffix();
  ExportSummary summary;
  try {
    Writer w{config.out};
    {
      Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                  config.out + ": HDF5: cannot create " + tmp);
      Handle data = w.Group(file.get(), "data");
      std::set<int> tasks;
      for (size_t i = 0; i < chosen.size(); ++i) {
        WriteDemo(w, data.get(), int(i), ds, *chosen[i]);
        summary.samples += chosen[i]->length;
        tasks.insert(chosen[i]->task);
      }
      summary.demos = int(chosen.size());
      // one task: its instruction, as a LIBERO task file has it; several: each demo's attribute
      std::string problem = ds.info.suite, instruction;
      if (tasks.size() == 1)
        for (const core::TaskInfo& t : ds.info.tasks)
          if (t.id == *tasks.begin()) problem = t.name, instruction = t.instruction;
      json info = core::InfoToJson(ds.info);
      w.Int(data.get(), "total", summary.samples);
      w.Text(data.get(), "env_name", "fdbench-" + ds.info.suite);
      w.Text(data.get(), "problem_info", json{{"problem_name", problem}, {"language_instruction", instruction},
                                              {"domain_name", "fdbench"}}.dump());
      w.Text(data.get(), "env_args", json{{"type", 1}, {"env_name", "fdbench-" + ds.info.suite},
                                          {"env_kwargs", {{"control_freq", ds.info.control_hz},
                                                          {"camera_names", ds.info.cameras}}}}.dump());
      w.Text(data.get(), "macros_image_convention", "opencv");
      w.Text(data.get(), "fdbench_dataset", info.dump());
      if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) throw Error(config.out + ": HDF5: flush failed (disk full?)");
    }
    std::error_code ec;
    fs::rename(tmp, config.out, ec);
    if (ec) throw Error(config.out + ": cannot rename " + tmp + " into place: " + ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  return summary;
}

}  // namespace fdb::bench
