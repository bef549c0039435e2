// Gradient checking against central finite differences. The loss is evaluated with the float
// network but accumulated in double; the check compares the analytic gradient with the
// finite-difference one on sampled coordinates through the aggregate relative error
//   ||g_fd - g|| / max(||g_fd||, ||g||),
// which a dropped or mis-scaled term pushes far above the tolerance (tests prove this by
// perturbing a correct gradient).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace fdb::nn {

struct GradCheckResult {
  double rel_error = 0;      // aggregate relative error over the checked coordinates
  double max_abs_error = 0;  // largest |g_fd - g|
  int checked = 0;
};

// loss(params) -> value; `analytic` is dL/dparams at `params`. Checks `samples` coordinates
// drawn (without replacement) from a stream of `seed`, or all when samples >= size.
GradCheckResult CheckGradient(const std::function<double(const std::vector<float>&)>& loss,
                              std::vector<float> params, const std::vector<float>& analytic,
                              int samples, float eps = 1e-2f, uint64_t seed = 1);

}  // namespace fdb::nn
