// The provenance block every output carries: version (git hash), command, seed, date, machine.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace fdb::bench {

nlohmann::json MakeProvenance(const std::string& command, uint64_t seed,
                              const std::string& preset = "");

}  // namespace fdb::bench
