// One libFuzzer binary per target (FDB_FUZZ_TARGET names it; tests/fuzz/CMakeLists.txt).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fdb::fuzz::Target& target = fdb::fuzz::FindTarget(FDB_FUZZ_TARGET);
  fdb::fuzz::RunOne(target, data, size);
  return 0;
}
