#include "bench/provenance.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <ctime>
#include <thread>

#include "fdb_git_version.h"  // FDB_GIT_HASH, written at build time

namespace fdb::bench {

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
                                   {"threads", std::thread::hardware_concurrency()}}}};
  if (!preset.empty()) p["preset"] = preset;
  return p;
}

}  // namespace fdb::bench
