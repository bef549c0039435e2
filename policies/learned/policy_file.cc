#include "policies/learned/policy_file.h"

#include <cmath>

#include "core/error.h"
#include "core/framed.h"

namespace fdb::policies::learned {

using json = nlohmann::json;

namespace {
constexpr char kMagic[] = "FDBENCH-POLICY\n";
}

void SavePolicy(const std::string& path, const PolicyFile& f) {
  FDB_CHECK(static_cast<int64_t>(f.params.size()) == VlaNet(f.model).param_count());
  json h = {{"format", "fdbench-policy"},
            {"format_version", kPolicyFormatVersion},
            {"model", ToJson(f.model)},
            {"action_normalizer", f.actions.ToJson()},
            {"proprio_mean", f.proprio_mean},
            {"proprio_std", f.proprio_std},
            {"vocab", f.vocab},
            {"suite", f.suite},
            {"control_hz", f.control_hz},
            {"execute_steps", f.execute_steps},
            {"training", f.training},
            {"demos_hash", f.demos_hash},
            {"param_count", f.params.size()}};
  std::string bin;
  core::PutFloats(bin, f.params.data(), f.params.size());
  core::WriteFramed(path, kMagic, std::move(h), bin);
}

PolicyFile LoadPolicy(const std::string& path, const std::string& expect_arch) {
  auto fail = [&](const std::string& why) -> void { throw Error("policy file " + path + ": " + why); };
  const core::Framed fr = core::ReadFramed(path, kMagic, "fdbench policy file", fail);
  const json& h = fr.header;
  PolicyFile f;
  try {
    if (h.at("format").get<std::string>() != "fdbench-policy") fail("not an fdbench policy");
    const int version = h.at("format_version").get<int>();
    if (version != kPolicyFormatVersion)
      fail("format version " + std::to_string(version) + ", this build reads " +
           std::to_string(kPolicyFormatVersion));
    try {
      f.model = ModelConfigFromJson(h.at("model"));
      f.actions = nn::ActionNormalizer::FromJson(h.at("action_normalizer"));
    } catch (const Error& e) {
      fail(e.what());
    }
    if (!expect_arch.empty() && f.model.arch != expect_arch)
      fail("a policy of architecture '" + f.model.arch + "', expected '" + expect_arch + "'");
    f.proprio_mean = h.at("proprio_mean").get<std::vector<float>>();
    f.proprio_std = h.at("proprio_std").get<std::vector<float>>();
    f.vocab = h.at("vocab").get<std::vector<std::string>>();
    f.suite = h.at("suite").get<std::string>();
    f.control_hz = h.at("control_hz").get<int>();
    f.execute_steps = h.at("execute_steps").get<int>();
    f.training = h.at("training");
    f.demos_hash = h.at("demos_hash").get<std::string>();
    const size_t count = h.at("param_count").get<size_t>();
    if (f.actions.dim() != f.model.action_dim) fail("action normaliser of another dimension");
    if (static_cast<int>(f.proprio_mean.size()) != f.model.proprio_dim ||
        f.proprio_std.size() != f.proprio_mean.size())
      fail("proprioception statistics of another dimension");
    for (size_t i = 0; i < f.proprio_std.size(); ++i)
      if (!std::isfinite(f.proprio_mean[i]) || !(f.proprio_std[i] > 0.f) || !std::isfinite(f.proprio_std[i]))
        fail("proprioception statistics must be finite with positive deviations");
    if (static_cast<int>(f.vocab.size()) != f.model.vocab || f.vocab.empty() || f.vocab[0] != "<unk>")
      fail("vocabulary does not match the model (size " + std::to_string(f.vocab.size()) + ")");
    if (f.execute_steps < 1 || f.control_hz < 1) fail("bad execute_steps or control_hz");
    const int64_t expect = VlaNet(f.model).param_count();
    if (static_cast<int64_t>(count) != expect || fr.payload_bytes() != count * sizeof(float))
      fail("holds " + std::to_string(fr.payload_bytes() / sizeof(float)) + " weights, its model has " +
           std::to_string(expect));
    f.params.resize(count);
    fr.TakeFloats(0, count, f.params.data());
    for (float v : f.params)
      if (!std::isfinite(v)) fail("non-finite weight");
  } catch (const json::exception& e) {
    fail(std::string("bad header field: ") + e.what());
  }
  return f;
}

}  // namespace fdb::policies::learned
