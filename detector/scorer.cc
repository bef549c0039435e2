#include "detector/scorer.h"

#include <cmath>

#include "core/error.h"

namespace fdb::detector {

core::MatrixF PoolWindows(const core::MatrixF& x, int w) {
  if (w < 1) throw Error("PoolWindows: window size must be >= 1, got " + std::to_string(w));
  if (x.rows() == 0 || x.cols() == 0)
    throw Error("PoolWindows: empty embeddings (" + std::to_string(x.rows()) + " x " +
                std::to_string(x.cols()) + ")");
  const int T = int(x.rows());
  const int n = NumWindows(T, w);
  core::MatrixF out(n, x.cols());
  for (int k = 0; k < n; ++k) {
    const int begin = k * w, len = std::min(w, T - begin);
    out.row(k) = x.middleRows(begin, len).colwise().sum() / float(len);
  }
  if (!out.allFinite()) {
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < x.cols(); ++j)
        if (!std::isfinite(x(t, j)))
          throw Error("embeddings: non-finite value at step " + std::to_string(t) + ", dim " +
                      std::to_string(j));
    throw Error("embeddings: window average overflows float32");
  }
  return out;
}

}  // namespace fdb::detector
