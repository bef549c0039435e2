#include "nn/gradcheck.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/random.h"

namespace fdb::nn {

GradCheckResult CheckGradient(const std::function<double(const std::vector<float>&)>& loss,
                              std::vector<float> params, const std::vector<float>& analytic,
                              int samples, float eps, uint64_t seed) {
  FDB_CHECK(params.size() == analytic.size());
  std::vector<size_t> idx(params.size());
  std::iota(idx.begin(), idx.end(), size_t{0});
  if (samples < int64_t(idx.size())) {
    core::Rng rng(seed, "gradcheck");
    for (size_t i = 0; i < size_t(samples); ++i) {
      const size_t j = i + size_t(rng.UniformInt(0, int(idx.size() - i - 1)));
      std::swap(idx[i], idx[j]);
    }
    idx.resize(size_t(samples));
  }
  double diff2 = 0, fd2 = 0, an2 = 0, maxabs = 0;
  for (size_t i : idx) {
    const float orig = params[i];
    params[i] = orig + eps;
    const double lp = loss(params);
    params[i] = orig - eps;
    const double lm = loss(params);
    params[i] = orig;
    // the step actually taken in float
    const double h = (double(orig + eps) - double(orig - eps));
    const double fd = (lp - lm) / h;
    diff2 += (fd - analytic[i]) * (fd - analytic[i]);
    fd2 += fd * fd;
    an2 += double(analytic[i]) * analytic[i];
    maxabs = std::max(maxabs, std::abs(fd - analytic[i]));
  }
  GradCheckResult r;
  r.checked = int(idx.size());
  r.max_abs_error = maxabs;
  r.rel_error = std::sqrt(diff2) / std::max({std::sqrt(fd2), std::sqrt(an2), 1e-12});
  return r;
}

}  // namespace fdb::nn
