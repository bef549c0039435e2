#include "bench/provenance.h"

#include <fstream>

#include <sys/utsname.h>
#include <unistd.h>

#include <ctime>
#include <thread>

#include "fdb_git_version.h"  // FDB_GIT_HASH, written at build time

namespace fdb::bench {

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    const size_t a = line.find_first_not_of(" \t", colon + 1);
    return a == std::string::npos ? "unknown CPU" : line.substr(a);
  }
  return "unknown CPU";
}

nlohmann::json MakeProvenance(const std::string& command, uint64_t seed, const std::string& preset) {
  char date[32];
  std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  utsname u{};
  uname(&u);
  char host[256] = "";
  gethostname(host, sizeof(host) - 1);
  nlohmann::json p = {{"fdbench_version", FDB_GIT_HASH},
                      {"command", command},
                      {"seed", seed},
                      {"date", date},
                      {"machine", {{"host", host},
                                   {"system", std::string(u.sysname) + " " + u.release},
                                   {"arch", u.machine},
                                   {"cpu", CpuModel()},
                                   {"threads", std::thread::hardware_concurrency()}}}};
  if (!preset.empty()) p["preset"] = preset;
  return p;
}

std::string BuildVersion() { return FDB_GIT_HASH; }

}  // namespace fdb::bench
