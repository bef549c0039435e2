#include "nn/threads.h"

#include <Eigen/Core>

namespace fdb::nn {

int SetThreads(int threads) {
  const int old = Eigen::nbThreads();
  Eigen::setNbThreads(threads < 1 ? 1 : threads);
  return old;
}

int Threads() { return Eigen::nbThreads(); }

}  // namespace fdb::nn
