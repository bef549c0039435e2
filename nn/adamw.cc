#include "nn/adamw.h"

#include <cmath>

#include "core/error.h"

namespace fdb::nn {

AdamW::AdamW(int64_t size, const AdamWOptions& options)
    : opt_(options), m_(Vec::Zero(size)), v_(Vec::Zero(size)) {
  FDB_CHECK(size > 0);
}

void AdamW::Restore(const Vec& m, const Vec& v, int64_t steps) {
  FDB_CHECK(m.size() == m_.size() && v.size() == v_.size() && steps >= 0);
  m_ = m;
  v_ = v;
  t_ = steps;
}

void AdamW::Step(float* params, const float* grad) {
  ++t_;
  MapVec p(params, m_.size());
  CMapVec g(grad, m_.size());
  const float b1 = opt_.beta1, b2 = opt_.beta2;
  const float c1 = 1.f - float(std::pow(double(b1), double(t_)));
  const float c2 = 1.f - float(std::pow(double(b2), double(t_)));
  const float step = opt_.lr / c1;
  const float inv_sqrt_c2 = 1.f / std::sqrt(c2);
  p *= 1.f - opt_.lr * opt_.weight_decay;
  m_ = b1 * m_ + (1.f - b1) * g;
  v_ = b2 * v_ + (1.f - b2) * g.cwiseAbs2();
  p.array() -= step * m_.array() / (v_.array().sqrt() * inv_sqrt_c2 + opt_.eps);
}

}  // namespace fdb::nn
