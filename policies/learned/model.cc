#include "policies/learned/model.h"

#include "core/error.h"
#include "core/random.h"
#include "sim/image.h"

namespace fdb::policies::learned {

using json = nlohmann::json;
using nn::Mat;

// ---- configuration --------------------------------------------------------------------------

namespace {
// the one list of fields (STYLE.md 9): name, member
template <typename F>
void VisitFields(ModelConfig& c, F&& f) {
  f("arch", c.arch);
  f("image_size", c.image_size);
  f("cameras", c.cameras);
  f("channels", c.channels);
  f("kernels", c.kernels);
  f("strides", c.strides);
  f("width", c.width);
  f("trunk_layers", c.trunk_layers);
  f("word_dim", c.word_dim);
  f("vocab", c.vocab);
  f("proprio_dim", c.proprio_dim);
  f("action_dim", c.action_dim);
  f("bins", c.bins);
  f("horizon", c.horizon);
  f("flow_layers", c.flow_layers);
  f("euler_steps", c.euler_steps);
}

void Validate(const ModelConfig& c) {
  auto bad = [](const std::string& what) { throw Error("policy model config: " + what); };
  if (c.arch != "openvla" && c.arch != "flow") bad("arch must be openvla or flow, not '" + c.arch + "'");
  if (c.image_size < 16 || c.image_size > 128) bad("image_size must be in [16, 128]");
  if (!sim::ValidSamples(c.image_samples)) bad("image_samples must be -1 (the scene's) or in [0, 16]");
  if (c.cameras < 1 || c.cameras > 2) bad("cameras must be 1 or 2");
  if (c.channels.empty() || c.channels.size() != c.kernels.size() ||
      c.channels.size() != c.strides.size())
    bad("channels, kernels and strides must be non-empty lists of one length");
  for (size_t i = 0; i < c.channels.size(); ++i)
    if (c.channels[i] < 1 || c.kernels[i] < 1 || c.kernels[i] % 2 == 0 || c.strides[i] < 1)
      bad("every channel count and stride must be positive and every kernel odd");
  if (c.flow_net != "mlp" && c.flow_net != "tokens")
    bad("flow_net must be mlp or tokens, not '" + c.flow_net + "'");
  if (c.width < 8 || c.trunk_layers < 1 || c.word_dim < 1 || c.vocab < 1 || c.proprio_dim < 1 ||
      c.action_dim < 1 || c.bins < 2 || c.horizon < 1 || c.flow_layers < 2 || c.euler_steps < 1)
    bad("sizes must be positive (width >= 8, bins >= 2, flow_layers >= 2)");
}
}  // namespace

json ToJson(const ModelConfig& config) {
  json j = json::object();
  ModelConfig c = config;
  VisitFields(c, [&](const char* name, auto& v) { j[name] = v; });
  if (c.flow_net != "mlp") j["flow_net"] = c.flow_net;
  if (c.image_samples != -1) j["image_samples"] = c.image_samples;
  return j;
}

ModelConfig ModelConfigFromJson(const json& j) {
  if (!j.is_object()) throw Error("policy model config: not a JSON object");
  ModelConfig c;
  size_t seen = 0;
  VisitFields(c, [&](const char* name, auto& v) {
    if (!j.contains(name)) throw Error(std::string("policy model config: missing field '") + name + "'");
    try {
      j.at(name).get_to(v);
    } catch (const json::exception&) {
      throw Error(std::string("policy model config: bad value of '") + name + "'");
    }
    ++seen;
  });
  if (j.contains("flow_net")) {  // optional (see ModelConfig::flow_net)
    if (!j.at("flow_net").is_string()) throw Error("policy model config: bad value of 'flow_net'");
    c.flow_net = j.at("flow_net").get<std::string>();
    ++seen;
  }
  if (j.contains("image_samples")) {  // optional (see ModelConfig::image_samples)
    if (!j.at("image_samples").is_number_integer()) throw Error("policy model config: bad value of 'image_samples'");
    c.image_samples = j.at("image_samples").get<int>();
    ++seen;
  }
  if (seen != j.size()) {
    ModelConfig known;
    for (const auto& item : j.items()) {
      const std::string& key = item.key();  // not a structured binding: lambdas capture it (clang 14)
      bool found = false;
      VisitFields(known, [&](const char* name, auto&) { found = found || key == name; });
      found = found || key == "flow_net" || key == "image_samples";
      if (!found) throw Error("policy model config: unknown field '" + key + "'");
    }
  }
  Validate(c);
  return c;
}

// ---- the network ----------------------------------------------------------------------------

VlaNet::VlaNet(const ModelConfig& config)
    : c_(config),
      words_(config.vocab, config.word_dim),
      word_dense_(config.word_dim, config.word_dim),
      prop_dense_(config.proprio_dim, config.word_dim),
      film_dense_(config.word_dim, 2 * config.width * config.trunk_layers),
      in_dense_(1, 1),
      ln_out_(config.width) {
  Validate(c_);
  int keypoints = 0;
  for (int cam = 0; cam < c_.cameras; ++cam) {
    std::vector<nn::Conv2d> convs;
    nn::ImageShape s{3, c_.image_size, c_.image_size};
    for (size_t i = 0; i < c_.channels.size(); ++i) {
      convs.emplace_back(s, c_.channels[i], c_.kernels[i], c_.strides[i], c_.kernels[i] / 2);
      s = convs.back().out_shape();
    }
    ss_.emplace_back(s);
    keypoints += ss_.back().out_dim();
    convs_.push_back(std::move(convs));
  }
  in_dense_ = nn::Dense(keypoints + 2 * c_.word_dim, c_.width);
  for (int l = 0; l < c_.trunk_layers; ++l) {
    blocks_.emplace_back(c_.width, c_.width);
    lns_.emplace_back(c_.width);
  }
  // registration order is the layout of the flat vector (and of policy files)
  for (int cam = 0; cam < c_.cameras; ++cam) {
    const std::string prefix = "cam" + std::to_string(cam);
    for (size_t i = 0; i < convs_[cam].size(); ++i)
      convs_[cam][i].Register(layout_, prefix + ".conv" + std::to_string(i));
    ss_[cam].Register(layout_, prefix + ".keypoints");
  }
  words_.Register(layout_, "words");
  word_dense_.Register(layout_, "words.dense");
  prop_dense_.Register(layout_, "proprio");
  film_dense_.Register(layout_, "film");
  in_dense_.Register(layout_, "trunk.in");
  for (int l = 0; l < c_.trunk_layers; ++l) {
    lns_[l].Register(layout_, "trunk.ln" + std::to_string(l));
    blocks_[l].Register(layout_, "trunk.block" + std::to_string(l));
  }
  ln_out_.Register(layout_, "trunk.ln_out");
  if (c_.arch == "openvla") {
    tokens_ = std::make_unique<nn::CategoricalHead>(
        nn::CategoricalHeadConfig{c_.width, c_.width, c_.action_dim, c_.bins});
    tokens_->Register(layout_, "head");
  } else {
    nn::FlowHeadConfig f;
    f.in_dim = c_.width;
    f.horizon = c_.horizon;
    f.action_dim = c_.action_dim;
    f.width = c_.width;
    f.layers = c_.flow_layers;
    f.euler_steps = c_.euler_steps;
    f.tokens = c_.flow_net == "tokens";
    flow_ = std::make_unique<nn::FlowHead>(f);
    flow_->Register(layout_, "head");
  }
}

void VlaNet::Init(float* p, uint64_t seed) const {
  core::Rng rng(seed, "policy-init");
  for (int cam = 0; cam < c_.cameras; ++cam) {
    for (const nn::Conv2d& conv : convs_[cam]) conv.Init(p, rng);
    ss_[cam].Init(p);
  }
  words_.Init(p, rng);
  word_dense_.Init(p, rng);
  prop_dense_.Init(p, rng);
  film_dense_.Init(p, rng);
  // FiLM starts as the identity map: (1 + 0) * u + 0
  ViewVec(p, film_dense_.w()).setZero();
  ViewVec(p, film_dense_.b()).setZero();
  in_dense_.Init(p, rng);
  for (int l = 0; l < c_.trunk_layers; ++l) {
    lns_[l].Init(p);
    blocks_[l].Init(p, rng);
  }
  ln_out_.Init(p);
  if (tokens_) tokens_->Init(p, rng);
  if (flow_) flow_->Init(p, rng);
}

double VlaNet::TrunkMacsPerSample() const {
  double macs = 0;
  for (const auto& convs : convs_)
    for (const nn::Conv2d& conv : convs) macs += conv.MacsPerImage();
  macs += double(in_dense_.in()) * c_.width + double(c_.trunk_layers) * c_.width * c_.width;
  return macs;
}

const Mat& VlaNet::Trunk(const float* p, const Inputs& in, Cache& cache) const {
  const int B = in.batch();
  FDB_CHECK(static_cast<int>(in.images.size()) == c_.cameras);
  FDB_CHECK(in.proprio.rows() == c_.proprio_dim && static_cast<int>(in.words.size()) == B);
  cache.cams.resize(c_.cameras);
  // image encoders
  for (int cam = 0; cam < c_.cameras; ++cam) {
    Cache::Camera& cc = cache.cams[cam];
    const auto& convs = convs_[cam];
    FDB_CHECK(in.images[cam].rows() == convs.front().in_shape().size() && in.images[cam].cols() == B);
    cc.act.resize(convs.size());
    cc.conv.resize(convs.size());
    const Mat* cur = &in.images[cam];
    for (size_t i = 0; i < convs.size(); ++i) {
      convs[i].Forward(p, *cur, cc.act[i], cc.conv[i]);
      if (i + 1 < convs.size()) cc.act[i] = cc.act[i].cwiseMax(0.f);
      cur = &cc.act[i];
    }
    ss_[cam].Forward(p, *cur, cc.keypoints, cc.ss);
  }
  // instruction: the mean of its word embeddings
  cache.word_ids.clear();
  for (const auto& w : in.words) {
    FDB_CHECK(!w.empty());
    cache.word_ids.insert(cache.word_ids.end(), w.begin(), w.end());
  }
  words_.Forward(p, cache.word_ids, cache.words_flat);
  cache.word_mean.resize(c_.word_dim, B);
  for (int b = 0, k = 0; b < B; ++b) {
    const int n = static_cast<int>(in.words[b].size());
    cache.word_mean.col(b) = cache.words_flat.middleCols(k, n).rowwise().sum() / float(n);
    k += n;
  }
  word_dense_.Forward(p, cache.word_mean, cache.word_pre);
  nn::Gelu(cache.word_pre, cache.word_feat);
  film_dense_.Forward(p, cache.word_feat, cache.film);
  prop_dense_.Forward(p, in.proprio, cache.prop_pre);
  nn::Gelu(cache.prop_pre, cache.prop_feat);
  // trunk
  cache.trunk_in.resize(in_dense_.in(), B);
  int row = 0;
  for (int cam = 0; cam < c_.cameras; ++cam) {
    const Mat& kp = cache.cams[cam].keypoints;
    cache.trunk_in.middleRows(row, kp.rows()) = kp;
    row += static_cast<int>(kp.rows());
  }
  cache.trunk_in.middleRows(row, c_.word_dim) = cache.word_feat;
  cache.trunk_in.middleRows(row + c_.word_dim, c_.word_dim) = cache.prop_feat;
  const int L = c_.trunk_layers, W = c_.width;
  cache.z.resize(L + 1);
  cache.u.resize(L);
  cache.v.resize(L);
  cache.pre.resize(L);
  cache.ln.resize(L);
  in_dense_.Forward(p, cache.trunk_in, cache.z[0]);
  for (int l = 0; l < L; ++l) {
    lns_[l].Forward(p, cache.z[l], cache.u[l], cache.ln[l]);
    const auto g = cache.film.middleRows(2 * W * l, W);
    const auto beta = cache.film.middleRows(2 * W * l + W, W);
    cache.v[l] = (cache.u[l].array() * (1.f + g.array()) + beta.array()).matrix();
    blocks_[l].Forward(p, cache.v[l], cache.pre[l]);
    nn::Gelu(cache.pre[l], cache.scratch);
    cache.z[l + 1] = cache.z[l] + cache.scratch;
  }
  ln_out_.Forward(p, cache.z[L], cache.h, cache.ln_out);
  return cache.h;
}

void VlaNet::TrunkBackward(const float* p, const Inputs& in, const Mat& dh, Cache& cache,
                           float* grad) const {
  const int B = in.batch(), L = c_.trunk_layers, W = c_.width;
  FDB_CHECK(dh.rows() == W && dh.cols() == B);
  ln_out_.Backward(p, dh, cache.ln_out, grad, &cache.dz);
  cache.dfilm.setZero(2 * W * L, B);
  for (int l = L - 1; l >= 0; --l) {
    // z_{l+1} = z_l + gelu(pre_l): dz flows to z_l directly and through the block
    nn::GeluBackward(cache.pre[l], cache.dz, cache.dtmp);
    blocks_[l].Backward(p, cache.v[l], cache.pre[l], cache.dtmp, grad, &cache.dv, cache.scratch);
    cache.dfilm.middleRows(2 * W * l, W) = (cache.dv.array() * cache.u[l].array()).matrix();
    cache.dfilm.middleRows(2 * W * l + W, W) = cache.dv;
    const auto g = cache.film.middleRows(2 * W * l, W);
    cache.du = (cache.dv.array() * (1.f + g.array())).matrix();
    lns_[l].Backward(p, cache.du, cache.ln[l], grad, &cache.dtmp);
    cache.dz += cache.dtmp;
  }
  in_dense_.Backward(p, cache.trunk_in, cache.z[0], cache.dz, grad, &cache.dtrunk_in, cache.scratch);
  // word features: from the trunk input and from every FiLM map
  int row = 0;
  for (int cam = 0; cam < c_.cameras; ++cam) row += static_cast<int>(cache.cams[cam].keypoints.rows());
  cache.dword_feat = cache.dtrunk_in.middleRows(row, c_.word_dim);
  cache.dprop = cache.dtrunk_in.middleRows(row + c_.word_dim, c_.word_dim);
  film_dense_.Backward(p, cache.word_feat, cache.film, cache.dfilm, grad, &cache.dtmp, cache.scratch);
  cache.dword_feat += cache.dtmp;
  nn::GeluBackward(cache.word_pre, cache.dword_feat, cache.dword_pre);
  word_dense_.Backward(p, cache.word_mean, cache.word_pre, cache.dword_pre, grad, &cache.dword_mean,
                       cache.scratch);
  cache.dtmp.resize(c_.word_dim, static_cast<int64_t>(cache.word_ids.size()));
  for (int b = 0, k = 0; b < B; ++b) {
    const int n = static_cast<int>(in.words[b].size());
    for (int i = 0; i < n; ++i) cache.dtmp.col(k + i) = cache.dword_mean.col(b) / float(n);
    k += n;
  }
  words_.Backward(cache.word_ids, cache.dtmp, grad);
  nn::GeluBackward(cache.prop_pre, cache.dprop, cache.dprop_pre);
  prop_dense_.Backward(p, in.proprio, cache.prop_pre, cache.dprop_pre, grad, nullptr, cache.scratch);
  // image encoders (no gradient into the images)
  row = 0;
  for (int cam = 0; cam < c_.cameras; ++cam) {
    Cache::Camera& cc = cache.cams[cam];
    const auto& convs = convs_[cam];
    cc.dkeypoints = cache.dtrunk_in.middleRows(row, cc.keypoints.rows());
    row += static_cast<int>(cc.keypoints.rows());
    const size_t n = convs.size();
    ss_[cam].Backward(p, cc.act[n - 1], cc.dkeypoints, cc.ss, grad, &cc.dcur);
    for (size_t i = n; i-- > 0;) {
      if (i + 1 < n) {
        nn::ReluBackward(cc.act[i], cc.dcur, cc.dnext);
        std::swap(cc.dcur, cc.dnext);
      }
      const Mat& x = i == 0 ? in.images[cam] : cc.act[i - 1];
      convs[i].Backward(p, x, cc.dcur, cc.conv[i], grad, i == 0 ? nullptr : &cc.dnext);
      if (i > 0) std::swap(cc.dcur, cc.dnext);
    }
  }
}

}  // namespace fdb::policies::learned
