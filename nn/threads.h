// Threads used by Eigen's matrix products (through OpenMP when the build has it).
#pragma once

namespace fdb::nn {

// Sets the number of threads of Eigen's GEMMs (1 = serial); returns the previous value.
int SetThreads(int threads);
int Threads();

}  // namespace fdb::nn
