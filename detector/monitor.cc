#include "detector/monitor.h"

#include <cmath>

#include "core/error.h"

namespace fdb::detector {

Monitor::Monitor(const HideAndSeek& det, const Band& band, const MonitorOptions& options)
    : band_(band) {
  if (!det.fitted()) throw Error("monitor: the detector is not trained");
  if (band.mu.empty() || band.mu.size() != band.sigma.size()) throw Error("monitor: empty band");
  if (options.max_windows < 1) throw Error("monitor: max_windows must be >= 1");
  d_ = det.input_dim();
  w_ = det.window();
  context_ = det.config().context;
  h_ = det.config().hidden;
  backbone_ = nn::MakeSequenceModel(det.config().backbone, d_, h_);
  nn::ParamLayout layout;
  backbone_->Register(layout);
  head_w_ = layout.Add("head.w", 1, h_);
  head_b_ = layout.Add("head.b", 1, 1);
  FDB_CHECK(size_t(layout.size()) == det.params().size());
  params_ = det.params();
  mean_ = nn::CMapVec(det.feature_mean().data(), d_);
  inv_std_ = nn::CMapVec(det.feature_scale().data(), d_);
  sum_ = nn::Vec::Zero(d_);
  z_ = nn::Vec::Zero(d_);
  y_ = nn::Vec::Zero(h_);
  const int cap = context_ == 0 ? options.max_windows : context_;
  state_ = backbone_->NewStream(cap);
  scratch_ = backbone_->NewStream(cap);
  if (context_ > 0) ring_ = nn::Mat::Zero(d_, context_);
}

Monitor Monitor::Load(const std::string& path, const MonitorOptions& options) {
  auto loaded = HideAndSeek::Load(path);
  if (!loaded.band) throw Error("detector file " + path + " holds no band; save it with one for the monitor");
  return Monitor(*loaded.detector, *loaded.band, options);
}

void Monitor::Reset() {
  sum_.setZero();
  state_.Reset();
  count_ = windows_ = 0;
  first_alarm_ = -1;
  alarmed_ = false;
  last_ = MonitorOutput();
}

MonitorOutput Monitor::Step(std::span<const float> x) {
  if (int(x.size()) != d_)
    throw Error("monitor: embedding has " + std::to_string(x.size()) + " values, the detector expects " + std::to_string(d_));
  const nn::CMapVec v(x.data(), d_);
  if (!v.allFinite()) throw Error("monitor: non-finite value in the embedding at window " + std::to_string(windows_));
  sum_ += v;
  if (++count_ < w_) {
    MonitorOutput o = last_;
    o.updated = false;
    o.alarm = false;
    return o;
  }
  return ScoreWindow();
}

MonitorOutput Monitor::Finish() {
  if (count_ == 0) {
    MonitorOutput o = last_;
    o.updated = o.alarm = false;
    return o;
  }
  return ScoreWindow();
}

MonitorOutput Monitor::ScoreWindow() {
  z_.array() = (sum_.array() / float(count_) - mean_.array()) * inv_std_.array();
  sum_.setZero();
  count_ = 0;
  const float* p = params_.data();
  if (context_ == 0) {
    if (state_.t >= state_.capacity)
      throw Error("monitor: episode longer than max_windows = " + std::to_string(state_.capacity));
    backbone_->Step(p, z_.data(), state_, y_.data());
  } else {
    // the last `context` windows, oldest first, through a fresh state
    const int slot = windows_ % context_;
    ring_.col(slot) = z_;
    const int len = std::min(context_, windows_ + 1);
    scratch_.Reset();
    for (int i = 0; i < len; ++i) {
      const int s = (windows_ - len + 1 + i) % context_;
      backbone_->Step(p, ring_.col(s).data(), scratch_, y_.data());
    }
  }
  const float logit = nn::ViewVec(p, head_w_).dot(y_) + p[head_b_.offset];
  MonitorOutput o;
  o.score = 1.f / (1.f + std::exp(-logit));
  o.window_index = windows_;
  o.threshold = float(band_.upper(size_t(windows_)));
  o.alarm = band_.Alarm(size_t(windows_), o.score);
  o.updated = true;
  if (o.alarm && !alarmed_) {
    alarmed_ = true;
    first_alarm_ = windows_;
  }
  ++windows_;
  last_ = o;
  return o;
}

}  // namespace fdb::detector
