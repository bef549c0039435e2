// The provenance block every output carries: version (git hash), command, seed, date, machine.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace fdb::bench {

nlohmann::json MakeProvenance(const std::string& command, uint64_t seed,
                              const std::string& preset = "");

// The CPU's model name (/proc/cpuinfo), e.g. "AMD EPYC 9B45"; "unknown CPU" when unreadable.
// Timings in tables say which CPU they came from.
std::string CpuModel();

// The git commit this binary was built from (with "-dirty" for uncommitted changes).
std::string BuildVersion();

}  // namespace fdb::bench
