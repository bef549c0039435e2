#include "nn/action_codec.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace fdb::nn {

namespace {

// numpy.quantile's default ("linear"): position q (n - 1) between the order statistics
double Quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * double(sorted.size() - 1);
  const size_t lo = size_t(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - double(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

float Clip1(float x) { return std::min(1.f, std::max(-1.f, x)); }

}  // namespace

ActionNormalizer ActionNormalizer::Fit(const float* actions, int64_t n, int dim,
                                       const std::vector<bool>& absolute) {
  if (n <= 0) throw Error("ActionNormalizer::Fit: no actions to fit the statistics on");
  if (dim <= 0) throw Error("ActionNormalizer::Fit: action dimension " + std::to_string(dim) + " is not positive");
  if (int64_t(absolute.size()) != dim)
    throw Error("ActionNormalizer::Fit: 'absolute' has " + std::to_string(absolute.size()) +
                " entries for " + std::to_string(dim) + " action dimensions");
  ActionNormalizer r;
  r.low_.resize(size_t(dim));
  r.high_.resize(size_t(dim));
  r.absolute_ = absolute;
  std::vector<double> col(static_cast<size_t>(n));
  for (int j = 0; j < dim; ++j) {
    for (int64_t i = 0; i < n; ++i) {
      const float x = actions[i * dim + j];
      if (!std::isfinite(x))
        throw Error("ActionNormalizer::Fit: action " + std::to_string(i) + " dimension " +
                    std::to_string(j) + " is not finite (" + std::to_string(x) + ")");
      col[size_t(i)] = x;
    }
    std::sort(col.begin(), col.end());
    r.low_[size_t(j)] = float(Quantile(col, 0.01));
    r.high_[size_t(j)] = float(Quantile(col, 0.99));
  }
  return r;
}

void ActionNormalizer::Normalize(const float* a, float* out) const {
  for (size_t j = 0; j < low_.size(); ++j) {
    if (absolute_[j]) {
      out[j] = Clip1(a[j]);
    } else {
      const float lo = low_[j], hi = high_[j];
      // a degenerate dimension (q01 == q99) carries no information: 0
      out[j] = hi > lo ? Clip1(2.f * (a[j] - lo) / (hi - lo) - 1.f) : 0.f;
    }
  }
}

void ActionNormalizer::Unnormalize(const float* n, float* out) const {
  for (size_t j = 0; j < low_.size(); ++j) {
    const float x = Clip1(n[j]);
    if (absolute_[j]) {
      out[j] = x;
    } else {
      const float lo = low_[j], hi = high_[j];
      out[j] = hi > lo ? lo + 0.5f * (x + 1.f) * (hi - lo) : lo;
    }
  }
}

nlohmann::json ActionNormalizer::ToJson() const {
  nlohmann::json j;
  j["low"] = low_;
  j["high"] = high_;
  nlohmann::json abs = nlohmann::json::array();
  for (bool b : absolute_) abs.push_back(b);
  j["absolute"] = abs;
  return j;
}

ActionNormalizer ActionNormalizer::FromJson(const nlohmann::json& j) {
  const std::string where = "action normalizer JSON: ";
  if (!j.is_object()) throw Error(where + "expected an object with 'low', 'high' and 'absolute'");
  auto array = [&](const char* field) -> const nlohmann::json& {
    if (!j.contains(field)) throw Error(where + "missing field '" + field + "'");
    const auto& a = j.at(field);
    if (!a.is_array()) throw Error(where + "field '" + field + "' is not an array");
    return a;
  };
  const auto& lo = array("low");
  const auto& hi = array("high");
  const auto& ab = array("absolute");
  if (lo.empty()) throw Error(where + "field 'low' is empty");
  if (hi.size() != lo.size())
    throw Error(where + "field 'high' has " + std::to_string(hi.size()) + " entries, 'low' " +
                std::to_string(lo.size()));
  if (ab.size() != lo.size())
    throw Error(where + "field 'absolute' has " + std::to_string(ab.size()) + " entries, 'low' " +
                std::to_string(lo.size()));
  ActionNormalizer r;
  auto number = [&](const nlohmann::json& a, const char* field, size_t i) {
    const auto& x = a[i];
    if (!x.is_number() || !std::isfinite(x.get<double>()))
      throw Error(where + "field '" + field + "'[" + std::to_string(i) + "] is not a finite number");
    return x.get<float>();
  };
  for (size_t i = 0; i < lo.size(); ++i) {
    r.low_.push_back(number(lo, "low", i));
    r.high_.push_back(number(hi, "high", i));
    if (r.high_.back() < r.low_.back())
      throw Error(where + "field 'high'[" + std::to_string(i) + "] is below 'low'[" + std::to_string(i) + "]");
    if (!ab[i].is_boolean())
      throw Error(where + "field 'absolute'[" + std::to_string(i) + "] is not a boolean");
    r.absolute_.push_back(ab[i].get<bool>());
  }
  return r;
}

int32_t Tokenize(float x, int bins) {
  FDB_CHECK(bins > 0);
  FDB_CHECK_MSG(!std::isnan(x), "Tokenize: NaN (normalise and validate actions first)");
  const double c = std::min(1.0, std::max(-1.0, double(x)));
  const int32_t t = int32_t(std::floor((c + 1.0) * 0.5 * bins));
  return std::min(t, int32_t(bins - 1));
}

float Detokenize(int32_t token, int bins) {
  FDB_CHECK(bins > 0 && token >= 0 && token < bins);
  return float(-1.0 + (double(token) + 0.5) * 2.0 / double(bins));
}

}  // namespace fdb::nn
