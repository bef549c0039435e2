// MuJoCo ownership and loading: mjModel / mjData behind unique_ptr with deleters, asset paths,
// and loading that treats every MuJoCo warning as an error.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <string>

namespace fdb::sim {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// The assets/ folder: $FDB_ASSETS when set, else the source tree's assets/ at build time.
std::string AssetsDir();
// AssetsDir() + "/" + relative, checked to exist (fdb::Error naming the path otherwise).
std::string AssetPath(const std::string& relative);

// Loads an MJCF file; throws fdb::Error with MuJoCo's message (naming the file) on failure or
// on any compiler warning.
ModelPtr LoadModel(const std::string& path);
// Loads an MJCF model from a string (for small physics tests).
ModelPtr LoadModelFromString(const std::string& xml);

DataPtr MakeData(const mjModel* m);

// The first simulation warning raised in d (mjData::warning counters), or "" when none.
std::string FirstWarning(const mjData* d);

// MuJoCo reports warnings through a process-wide callback; this installs one that counts
// them (thread-safe) so that tests can fail on any warning, and returns the count so far.
void InstallWarningCounter();
int WarningCount();
std::string LastWarning();

}  // namespace fdb::sim
