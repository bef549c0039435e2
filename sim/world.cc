#include "sim/world.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/error.h"

#ifndef FDB_SOURCE_ASSETS
#define FDB_SOURCE_ASSETS "assets"
#endif

namespace fdb::sim {

std::string AssetsDir() {
  if (const char* env = std::getenv("FDB_ASSETS"); env && *env) return env;
  return FDB_SOURCE_ASSETS;
}

std::string AssetPath(const std::string& relative) {
  std::string path = AssetsDir() + "/" + relative;
  if (!std::filesystem::exists(path)) {
    throw Error("asset not found: " + path + " (set FDB_ASSETS to the assets/ folder)");
  }
  return path;
}

namespace {

ModelPtr Checked(mjModel* m, const char* err, const std::string& what) {
  if (!m) throw Error("cannot load MJCF " + what + ": " + err);
  if (err[0] != '\0') {
    mj_deleteModel(m);
    throw Error("MJCF " + what + " loads with a warning: " + err);
  }
  return ModelPtr(m);
}

}  // namespace

ModelPtr LoadModel(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("MJCF file not found: " + path);
  char err[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  return Checked(m, err, path);
}

ModelPtr LoadModelFromString(const std::string& xml) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "inline.xml";
  if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(xml.size())) != 0) {
    throw Error("cannot create an in-memory MJCF file");
  }
  int i = mj_findFileVFS(&vfs, name);
  std::memcpy(vfs.filedata[i], xml.data(), xml.size());
  char err[1024] = "";
  mjModel* m = mj_loadXML(name, &vfs, err, sizeof(err));
  mj_deleteVFS(&vfs);
  return Checked(m, err, "<inline>");
}

DataPtr MakeData(const mjModel* m) {
  mjData* d = mj_makeData(m);
  FDB_CHECK(d != nullptr);
  return DataPtr(d);
}

std::string FirstWarning(const mjData* d) {
  static const char* kNames[mjNWARNING] = {"inertia", "contactfull", "cnstrfull", "vgeomfull",
                                          "badqpos", "badqvel",     "badqacc",   "badctrl"};
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number > 0) return kNames[i];
  }
  return "";
}

namespace {
std::atomic<int> g_warnings{0};
std::mutex g_last_mu;
std::string g_last;  // guarded by g_last_mu; MuJoCo's callback is process-wide by design
void CountWarning(const char* msg) {
  g_warnings.fetch_add(1);
  std::lock_guard<std::mutex> lock(g_last_mu);
  g_last = msg;
}
}  // namespace

void InstallWarningCounter() { mju_user_warning = CountWarning; }
int WarningCount() { return g_warnings.load(); }
std::string LastWarning() {
  std::lock_guard<std::mutex> lock(g_last_mu);
  return g_last;
}

}  // namespace fdb::sim
