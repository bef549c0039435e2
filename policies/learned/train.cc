#include "policies/learned/train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numeric>
#include <optional>

#include "core/dataset.h"
#include "core/error.h"
#include "core/files.h"
#include "core/framed.h"
#include "core/progress.h"
#include "core/random.h"
#include "nn/adamw.h"
#include "nn/threads.h"
#include "policies/learned/inputs.h"
#include "policies/learned/policy_file.h"
#include "sim/image.h"

namespace fdb::policies::learned {

using json = nlohmann::json;
using nn::Mat;

json ToJson(const TrainConfig& c) {
  json j = {{"arch", c.arch},
          {"demos", c.demos},
          {"suite", c.suite},
          {"demos_per_task", c.demos_per_task},
          {"tasks", c.tasks},
          {"epochs", c.epochs},
          {"batch", c.batch},
          {"width", c.width},
          {"trunk_layers", c.trunk_layers},
          {"horizon", c.horizon},
          {"execute_steps", c.execute_steps},
          {"lr", c.lr},
          {"weight_decay", c.weight_decay},
          {"warmup_steps", c.warmup_steps},
          {"grad_clip", c.grad_clip},
          {"shift_pad", c.shift_pad},
          {"color_jitter", c.color_jitter},
          {"seed", c.seed}};
  if (c.flow_net != "mlp") j["flow_net"] = c.flow_net;  // as ModelConfig: older files keep their bytes
  if (!c.more_demos.empty()) j["more_demos"] = c.more_demos;  // likewise
  if (!c.init.empty()) j["init"] = c.init;
  return j;
}

namespace {

constexpr char kCheckpointMagic[] = "FDBENCH-POLICY-CHECKPOINT\n";
constexpr int kCheckpointVersion = 1;

// The demonstrations in memory: per episode its images, proprioception, actions and words.
struct Demo {
  int id = 0, task = 0, length = 0;
  std::vector<uint8_t> images;  // [T, V, S, S, 3]
  core::MatrixF proprio;        // [T, P]
  core::MatrixF actions;        // [T, A] clean expert actions
  std::vector<int32_t> words;
  std::string instruction;
};

struct Demos {
  std::string suite;
  int control_hz = 0;
  int cameras = 0, size = 0, proprio_dim = 0, action_dim = 0;
  int samples = -1;  // the images' multisamples (fdbench demos --image-samples; -1 = the scene's)
  std::vector<std::string> vocab;
  std::vector<Demo> episodes;
  std::string hash;
  json recipe;  // how the folder was made (fdbench demos' settings), for DemosCommand
  std::vector<json> more_recipes;  // the same for each of more_demos
};

std::string SamplesText(int samples) {
  return samples < 0 ? std::string("the scene's multisampling") : std::to_string(samples) + " multisamples";
}

// the folder's recipe: the settings of `fdbench demos` its provenance records
json DemosRecipe(const core::Dataset& ds) {
  json r = {{"suite", ds.info.suite}};
  for (const char* key : {"seed", "per_task", "noise", "image_size", "image_samples", "handoff"})
    if (ds.info.provenance.contains(key)) r[key] = ds.info.provenance.at(key);
  return r;
}

Demos LoadDemos(const TrainConfig& cfg) {
  if (cfg.demos.empty()) throw Error("train-policy: --demos is required");
  std::vector<std::string> folders = {cfg.demos};
  folders.insert(folders.end(), cfg.more_demos.begin(), cfg.more_demos.end());
  Demos out;
  std::vector<std::string> texts;
  std::vector<std::string> hashes;
  for (size_t f = 0; f < folders.size(); ++f) {
    const std::string& folder = folders[f];
    if (!std::filesystem::exists(folder + "/dataset.json"))
      throw Error("demonstrations " + folder + ": no dataset.json (not a folder written by fdbench demos)");
    const core::Dataset ds = core::OpenDataset(folder);
    int samples = -1;
    if (const auto it = ds.info.provenance.find("image_samples"); it != ds.info.provenance.end()) {
      // recorded only when not the scene's, so -1 is not a recorded value
      if (!it->is_number_integer() || it->get<int>() < 0 || !sim::ValidSamples(it->get<int>()))
        throw Error("demonstrations " + folder + ": bad image_samples " + it->dump() + " in its dataset.json");
      samples = it->get<int>();
    }
    if (f == 0) {
      out.suite = ds.info.suite;
      out.control_hz = ds.info.control_hz;
      out.recipe = DemosRecipe(ds);
      out.samples = samples;
    } else {
      if (ds.info.suite != out.suite)
        throw Error("demonstrations " + folder + " are of suite '" + ds.info.suite + "', but " + cfg.demos + "'s are of '" +
                    out.suite + "'");
      if (samples != out.samples)
        throw Error("demonstrations " + folder + "'s images have " + SamplesText(samples) + ", but " + cfg.demos +
                    "'s have " + SamplesText(out.samples));
      out.more_recipes.push_back(DemosRecipe(ds));
    }
    if (!cfg.suite.empty() && cfg.suite != ds.info.suite)
      throw Error("demonstrations " + folder + " are of suite '" + ds.info.suite + "', not '" + cfg.suite + "'");
    std::map<int, int> taken;  // task -> demonstrations kept
    const size_t kept_before = out.episodes.size();
    for (const core::TaskInfo& t : ds.info.tasks) texts.push_back(t.instruction);
    for (const core::EpisodeMeta& meta : ds.metas) {
      if (!meta.success) continue;  // only successful demonstrations are trained on
      if (!cfg.tasks.empty() && std::find(cfg.tasks.begin(), cfg.tasks.end(), meta.task) == cfg.tasks.end())
        continue;
      if (cfg.demos_per_task > 0 && taken[meta.task] >= cfg.demos_per_task) continue;
      core::Episode e = core::LoadEpisode(ds, meta);
      const std::string where = "demonstrations " + folder + ": episode " + std::to_string(e.id);
      if (!e.images) throw Error(where + " has no images (record demonstrations with fdbench demos)");
      if (!e.proprio) throw Error(where + " has no proprioception");
      const auto& sh = e.images->shape;
      if (sh.size() != 5 || sh[0] != e.length || sh[3] != sh[2] || sh[4] != 3)
        throw Error(where + ": images must be [T, V, S, S, 3]");
      const int cams = static_cast<int>(sh[1]), size = static_cast<int>(sh[2]);
      if (out.episodes.empty()) {
        out.cameras = cams;
        out.size = size;
        out.proprio_dim = static_cast<int>(e.proprio->cols());
        out.action_dim = static_cast<int>(e.actions.cols());
      } else if (cams != out.cameras || size != out.size) {
        throw Error(where + ": images of " + std::to_string(cams) + " x " + std::to_string(size) + " x " +
                    std::to_string(size) + ", the first demonstration's are " + std::to_string(out.cameras) +
                    " x " + std::to_string(out.size) + " x " + std::to_string(out.size));
      }
      if (size < 16 || size > 128) throw Error(where + ": image size " + std::to_string(size) + " outside [16, 128]");
      if (e.proprio->cols() != out.proprio_dim || e.actions.cols() != out.action_dim)
        throw Error(where + ": proprioception or actions of another dimension");
      if (e.length < 1) throw Error(where + " is empty");
      if (!e.actions.allFinite()) throw Error(where + ": non-finite action (NaN or infinity)");
      if (!e.proprio->allFinite()) throw Error(where + ": non-finite proprioception");
      ++taken[meta.task];
      Demo d;
      d.id = e.id;
      d.task = e.task;
      d.length = e.length;
      d.instruction = e.instruction;
      for (const core::TaskInfo& t : ds.info.tasks)
        if (d.instruction.empty() && t.id == e.task) d.instruction = t.instruction;
      texts.push_back(d.instruction);
      d.images = std::move(e.images->data);
      d.proprio = std::move(*e.proprio);
      d.actions = std::move(e.actions);
      // the content hash covers what training reads
      std::string h = d.instruction;
      h += core::HashHex(reinterpret_cast<const char*>(d.images.data()), d.images.size());
      h += core::HashHex(reinterpret_cast<const char*>(d.proprio.data()), d.proprio.size() * sizeof(float));
      h += core::HashHex(reinterpret_cast<const char*>(d.actions.data()), d.actions.size() * sizeof(float));
      hashes.push_back(h);
      out.episodes.push_back(std::move(d));
    }
    if (out.episodes.size() == kept_before)
      throw Error("demonstrations " + folder + ": no successful demonstration" +
                  (cfg.tasks.empty() ? std::string() : std::string(" of the chosen tasks")));
  }
  out.vocab = BuildVocab(texts);
  for (Demo& d : out.episodes) d.words = WordIds(out.vocab, d.instruction);
  std::string all;
  for (const std::string& h : hashes) all += h;
  out.hash = core::HashHex(all);
  return out;
}

// (episode, step) of every training sample
struct SampleRef {
  int episode = 0, t = 0;
};

double Schedule(const TrainConfig& c, int64_t step, int64_t total) {
  if (step < c.warmup_steps) return c.lr * double(step + 1) / double(c.warmup_steps);
  const double progress = double(step - c.warmup_steps) / double(std::max<int64_t>(1, total - c.warmup_steps));
  return c.lr * 0.5 * (1.0 + std::cos(M_PI * std::min(1.0, progress)));
}

// the configuration without its folders and files, which may move: their content is in the
// demonstrations' hash and the init file's weights hash, which the callers add
json WithoutPaths(const TrainConfig& c) {
  json j = ToJson(c);
  j.erase("demos");
  if (!c.more_demos.empty()) j["more_demos"] = c.more_demos.size();
  j.erase("init");
  return j;
}

std::string CheckpointKey(const TrainConfig& c, const ModelConfig& m, const std::string& demos_hash) {
  json j = WithoutPaths(c);
  j["model"] = ToJson(m);
  j["demos_hash"] = demos_hash;
  return core::HashHex(j.dump());
}

// the shortest decimal that reads back as the same float
std::string FloatText(double v) {
  char b[40];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(b, sizeof(b), "%.*g", digits, v);
    if (static_cast<float>(std::strtod(b, nullptr)) == static_cast<float>(v)) break;
  }
  return b;
}

}  // namespace

std::string DemosCommand(const json& r, const std::string& placeholder) {
  std::string s = "fdbench demos --suite " + r.value("suite", std::string("?"));
  if (r.contains("per_task")) s += " --per-task " + std::to_string(r.at("per_task").get<int>());
  if (r.contains("seed")) s += " --seed " + std::to_string(r.at("seed").get<uint64_t>());
  if (r.contains("noise")) s += " --noise " + FloatText(r.at("noise").get<double>());
  if (r.contains("image_size")) s += " --image-size " + std::to_string(r.at("image_size").get<int>());
  if (r.contains("image_samples")) s += " --image-samples " + std::to_string(r.at("image_samples").get<int>());
  if (r.contains("handoff")) {
    const json& h = r.at("handoff");
    s += " --handoff-policy " + h.at("policy").get<std::string>();
    if (h.contains("weights_hash")) s += " --handoff-policy-file HANDOFF";
    s += " --handoff-steps " + std::to_string(h.at("steps").at(0).get<int>()) + "," +
         std::to_string(h.at("steps").at(1).get<int>());
  }
  return s + " --out " + placeholder;
}

std::string TrainCommand(const TrainConfig& c) {
  std::string s = "fdbench train-policy --arch " + c.arch;
  if (!c.suite.empty()) s += " --suite " + c.suite;
  s += " --demos DEMOS";
  for (size_t i = 0; i < c.more_demos.size(); ++i) {
    s += i ? "," : " --more-demos ";
    s += "DEMOS";
    s += std::to_string(i + 2);
  }
  if (c.demos_per_task > 0) s += " --demos-per-task " + std::to_string(c.demos_per_task);
  if (!c.tasks.empty()) {
    s += " --task ";
    for (size_t i = 0; i < c.tasks.size(); ++i) s += (i ? "," : "") + std::to_string(c.tasks[i]);
  }
  s += " --epochs " + std::to_string(c.epochs) + " --batch " + std::to_string(c.batch) + " --width " +
       std::to_string(c.width) + " --trunk-layers " + std::to_string(c.trunk_layers);
  if (c.arch == "flow")
    s += " --horizon " + std::to_string(c.horizon) + " --execute-steps " + std::to_string(c.execute_steps);
  if (c.arch == "flow" && c.flow_net != "mlp") s += " --flow-net " + c.flow_net;
  s += " --lr " + FloatText(c.lr) + " --weight-decay " + FloatText(c.weight_decay) + " --warmup " +
       std::to_string(c.warmup_steps) + " --shift " + std::to_string(c.shift_pad);
  if (c.color_jitter) s += " --color-jitter";
  if (!c.init.empty()) s += " --init INIT";
  return s + " --seed " + std::to_string(c.seed) + " --out OUT";
}

TrainResult TrainPolicy(const TrainConfig& cfg) {
  if (cfg.arch != "openvla" && cfg.arch != "flow")
    throw Error("train-policy: --arch must be openvla or flow, not '" + cfg.arch + "'");
  if (cfg.out.empty()) throw Error("train-policy: --out is required");
  if (cfg.epochs < 1 || cfg.batch < 1 || cfg.threads < 1 || cfg.horizon < 1 || cfg.execute_steps < 0 ||
      cfg.warmup_steps < 0 || !(cfg.lr > 0) || cfg.shift_pad < 0 || cfg.demos_per_task < 0)
    throw Error("train-policy: epochs, batch, threads and horizon must be positive, lr > 0");
  if (cfg.width < 8 || cfg.width > 4096) throw Error("train-policy: --width must be in [8, 4096]");
  if (cfg.flow_net != "mlp" && cfg.flow_net != "tokens")
    throw Error("train-policy: --flow-net must be mlp or tokens, not '" + cfg.flow_net + "'");
  if (cfg.arch != "flow" && cfg.flow_net != "mlp") throw Error("train-policy: --flow-net is for --arch flow");
  Demos demos = LoadDemos(cfg);
  // fine-tuning: the starting file, whose vocabulary the words keep (a DAgger round's new
  // demonstrations may miss an instruction variant; a word it has never seen is an error)
  std::optional<PolicyFile> init;
  if (!cfg.init.empty()) {
    init = LoadPolicy(cfg.init, cfg.arch);
    if (init->vocab != demos.vocab) {
      for (size_t w = 1; w < demos.vocab.size(); ++w)
        if (!std::binary_search(init->vocab.begin() + 1, init->vocab.end(), demos.vocab[w]))
          throw Error("train-policy: --init " + cfg.init + " has no word '" + demos.vocab[w] +
                      "' of these demonstrations' instructions");
      demos.vocab = init->vocab;
      for (Demo& d : demos.episodes) d.words = WordIds(demos.vocab, d.instruction);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const nn::ScopedThreads threads(cfg.threads);

  // the network
  ModelConfig mc;
  mc.arch = cfg.arch;
  mc.image_size = demos.size;
  mc.image_samples = demos.samples;
  mc.cameras = demos.cameras;
  mc.width = cfg.width;
  mc.trunk_layers = cfg.trunk_layers;
  mc.vocab = static_cast<int>(demos.vocab.size());
  mc.proprio_dim = demos.proprio_dim;
  mc.action_dim = demos.action_dim;
  mc.horizon = cfg.arch == "flow" ? cfg.horizon : 1;
  mc.flow_net = cfg.flow_net;
  const VlaNet net(mc);
  const int A = mc.action_dim, P = mc.proprio_dim, S = mc.image_size, V = mc.cameras;
  const int64_t pixels = int64_t(S) * S * 3;

  // normalisation statistics of the demonstrations: OpenVLA's action quantiles (the gripper,
  // the last dimension, absolute) and the proprioception's mean and deviation
  int64_t total_steps_data = 0;
  for (const Demo& d : demos.episodes) total_steps_data += d.length;
  core::MatrixF all_actions(total_steps_data, A);
  Eigen::VectorXd psum = Eigen::VectorXd::Zero(P), psq = Eigen::VectorXd::Zero(P);
  {
    int64_t r = 0;
    for (const Demo& d : demos.episodes) {
      all_actions.middleRows(r, d.length) = d.actions;
      r += d.length;
      psum += d.proprio.cast<double>().colwise().sum().transpose();
      psq += d.proprio.cast<double>().array().square().matrix().colwise().sum().transpose();
    }
  }
  std::vector<bool> absolute(A, false);
  absolute[A - 1] = true;
  PolicyFile file;
  file.model = mc;
  file.actions = nn::ActionNormalizer::Fit(all_actions.data(), total_steps_data, A, absolute);
  file.proprio_mean.resize(P);
  file.proprio_std.resize(P);
  for (int j = 0; j < P; ++j) {
    const double mean = psum[j] / double(total_steps_data);
    const double var = std::max(0.0, psq[j] / double(total_steps_data) - mean * mean);
    file.proprio_mean[j] = static_cast<float>(mean);
    file.proprio_std[j] = static_cast<float>(std::max(std::sqrt(var), 1e-2));
  }
  file.vocab = demos.vocab;
  file.suite = demos.suite;
  file.control_hz = demos.control_hz > 0 ? demos.control_hz : 20;
  file.execute_steps = cfg.arch == "flow" ? (cfg.execute_steps > 0 ? cfg.execute_steps : std::min(5, mc.horizon)) : 1;
  if (file.execute_steps > mc.horizon) throw Error("train-policy: --execute-steps exceeds the horizon");
  file.demos_hash = demos.hash;
  // fine-tuning: the starting file's normalisation (the tokens keep their meaning) and weights
  std::string init_hash;
  if (init) {
    // the same network; the images' multisample count may differ (a fine-tune onto cameras without
    // multisampling), and the new file takes the demonstrations' count
    ModelConfig same = init->model;
    same.image_samples = mc.image_samples;
    if (ToJson(same) != ToJson(mc))
      throw Error("train-policy: --init " + cfg.init + " is a network of " + ToJson(init->model).dump() +
                  ", but these options and demonstrations build " + ToJson(mc).dump());
    if (init->actions.absolute() != file.actions.absolute())
      throw Error("train-policy: --init " + cfg.init + " normalises other action dimensions as absolute");
    file.actions = init->actions;
    file.proprio_mean = init->proprio_mean;
    file.proprio_std = init->proprio_std;
    init_hash = core::HashHex(reinterpret_cast<const char*>(init->params.data()), init->params.size() * sizeof(float));
  }

  // normalised targets per demonstration step: tokens (openvla) or the chunk starting there
  // (flow; past the episode's end the robot holds still with the last gripper command)
  std::vector<core::MatrixF> norm_actions;
  for (const Demo& d : demos.episodes) {
    core::MatrixF n(d.length + mc.horizon, A);
    std::vector<float> hold(A, 0.f);
    hold[A - 1] = d.actions(d.length - 1, A - 1);
    for (int t = 0; t < d.length + mc.horizon; ++t)
      file.actions.Normalize(t < d.length ? d.actions.row(t).data() : hold.data(), n.row(t).data());
    norm_actions.push_back(std::move(n));
  }
  std::vector<SampleRef> refs;
  for (int e = 0; e < static_cast<int>(demos.episodes.size()); ++e)
    for (int t = 0; t < demos.episodes[e].length; ++t) refs.push_back({e, t});
  const int n = static_cast<int>(refs.size());
  const int64_t steps_per_epoch = (n + cfg.batch - 1) / cfg.batch;
  const int64_t total = steps_per_epoch * cfg.epochs;

  // parameters and optimiser, or the checkpoint of an interrupted run of the same training
  file.params.assign(size_t(net.param_count()), 0.f);
  if (init) {
    file.params = init->params;
  } else {
    net.Init(file.params.data(), cfg.seed);
  }
  nn::AdamWOptions ao;
  ao.lr = cfg.lr;
  ao.weight_decay = cfg.weight_decay;
  nn::AdamW opt(net.param_count(), ao);
  TrainResult result;
  result.samples = n;
  result.macs_per_step = net.TrunkMacsPerSample() * cfg.batch;
  const std::string ckpt = cfg.out + ".ckpt";
  const std::string key = CheckpointKey(cfg, mc, init ? demos.hash + "/init:" + init_hash : demos.hash);
  int64_t step = 0;
  double epoch_sum = 0;  // loss summed over the current epoch's samples
  std::vector<double> epoch_loss;
  double prior_seconds = 0;
  if (std::filesystem::exists(ckpt)) {
    auto fail = [&](const std::string& why) -> void {
      throw Error("checkpoint " + ckpt + ": " + why + " (delete it to start over)");
    };
    const core::Framed f = core::ReadFramed(ckpt, kCheckpointMagic, "policy training checkpoint", fail);
    const size_t pc = file.params.size();
    try {
      if (f.header.at("format_version").get<int>() != kCheckpointVersion) fail("another format version");
      if (f.header.at("key").get<std::string>() != key)
        fail("written by a training run with another configuration or other demonstrations");
      if (f.payload_bytes() != 3 * pc * sizeof(float)) fail("weights of another size");
      step = f.header.at("step").get<int64_t>();
      epoch_sum = f.header.at("epoch_sum").get<double>();
      epoch_loss = f.header.at("epoch_loss").get<std::vector<double>>();
      prior_seconds = f.header.at("seconds").get<double>();
      if (step < 1 || step > total || int64_t(epoch_loss.size()) != step / steps_per_epoch)
        fail("inconsistent progress");
    } catch (const json::exception& e) {
      fail(std::string("bad header: ") + e.what());
    }
    nn::Vec m(static_cast<Eigen::Index>(pc)), v(static_cast<Eigen::Index>(pc));
    f.TakeFloats(0, pc, file.params.data());
    f.TakeFloats(pc, pc, m.data());
    f.TakeFloats(2 * pc, pc, v.data());
    opt.Restore(m, v, step);
    result.resumed_from_step = step;
  }
  auto write_checkpoint = [&]() {
    const double secs = prior_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    json h = {{"format_version", kCheckpointVersion}, {"key", key},          {"step", step},
              {"epoch_sum", epoch_sum},               {"epoch_loss", epoch_loss}, {"seconds", secs}};
    std::string bin;
    core::PutFloats(bin, file.params.data(), file.params.size());
    core::PutFloats(bin, opt.first_moment().data(), size_t(opt.first_moment().size()));
    core::PutFloats(bin, opt.second_moment().data(), size_t(opt.second_moment().size()));
    core::WriteFramed(ckpt, kCheckpointMagic, std::move(h), bin);
  };

  // the loop
  core::ProgressBar bar("train-policy " + cfg.arch, size_t(total), cfg.quiet);
  if (step > 0) bar.Tick(size_t(step));
  std::vector<int> perm;
  int64_t perm_epoch = -1;
  Inputs in;
  VlaNet::Cache cache;
  nn::CategoricalHead::Cache tcache;
  nn::FlowHead::Cache fcache;
  std::vector<int32_t> targets;
  Mat chunks, dh;
  nn::FloatVector grad(file.params.size());
  const Augment augment{cfg.shift_pad, cfg.color_jitter};
  auto last_ckpt = std::chrono::steady_clock::now();
  for (; step < total; ++step) {
    const int64_t epoch = step / steps_per_epoch, in_epoch = step % steps_per_epoch;
    if (epoch != perm_epoch) {
      perm.resize(n);
      std::iota(perm.begin(), perm.end(), 0);
      core::Rng prng(cfg.seed, "bc-permutation", uint64_t(epoch));
      for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[prng.UniformInt(0, i)]);
      perm_epoch = epoch;
    }
    const int first = static_cast<int>(in_epoch * cfg.batch);
    const int B = std::min(cfg.batch, n - first);
    // the batch's inputs, augmented with draws from this step's stream
    core::Rng arng(cfg.seed, "bc-augment", uint64_t(step));
    in.images.resize(V);
    for (int c = 0; c < V; ++c) in.images[c].resize(pixels, B);
    in.proprio.resize(P, B);
    in.words.resize(B);
    targets.resize(size_t(B) * A);
    chunks.resize(int64_t(mc.horizon) * A, B);
    for (int b = 0; b < B; ++b) {
      const SampleRef r = refs[perm[first + b]];
      const Demo& d = demos.episodes[r.episode];
      for (int c = 0; c < V; ++c) {
        Shift sh;
        Jitter jt;
        augment.Draw(arng, &sh, &jt);
        ImageToInput(d.images.data() + (int64_t(r.t) * V + c) * pixels, S, in.images[c].col(b).data(),
                     cfg.shift_pad, sh, jt);
      }
      for (int j = 0; j < P; ++j)
        in.proprio(j, b) = (d.proprio(r.t, j) - file.proprio_mean[j]) / file.proprio_std[j];
      in.words[b] = d.words;
      const core::MatrixF& na = norm_actions[r.episode];
      if (mc.arch == "openvla") {
        for (int j = 0; j < A; ++j) targets[size_t(b) * A + j] = nn::Tokenize(na(r.t, j), mc.bins);
      } else {
        for (int k = 0; k < mc.horizon; ++k)
          for (int j = 0; j < A; ++j) chunks(int64_t(k) * A + j, b) = na(r.t + k, j);
      }
    }
    // forward, backward
    std::fill(grad.begin(), grad.end(), 0.f);
    const Mat& h = net.Trunk(file.params.data(), in, cache);
    double loss = 0;
    if (mc.arch == "openvla") {
      loss = net.token_head()->Loss(file.params.data(), h, targets, tcache, grad.data(), &dh);
    } else {
      core::Rng frng(cfg.seed, "bc-flow-noise", uint64_t(step));
      loss = net.flow_head()->Loss(file.params.data(), h, chunks, frng, fcache, grad.data(), &dh);
    }
    if (!std::isfinite(loss)) throw Error("train-policy: the loss became non-finite at step " + std::to_string(step));
    net.TrunkBackward(file.params.data(), in, dh, cache, grad.data());
    nn::MapVec g(grad.data(), int64_t(grad.size()));
    if (cfg.grad_clip > 0) {
      const double norm = std::sqrt(g.cast<double>().squaredNorm());
      if (norm > cfg.grad_clip) g *= float(cfg.grad_clip / norm);
    }
    opt.set_lr(static_cast<float>(Schedule(cfg, step, total)));
    opt.Step(file.params.data(), grad.data());
    epoch_sum += loss * B;
    if (in_epoch + 1 == steps_per_epoch) {
      epoch_loss.push_back(epoch_sum / n);
      epoch_sum = 0;
    }
    bar.Tick();
    char status[96];
    std::snprintf(status, sizeof status, "epoch %lld/%d loss %.4f", static_cast<long long>(epoch + 1),
                  cfg.epochs, loss);
    bar.SetStatus(status);
    const bool stop = cfg.stop_after_steps > 0 && step + 1 - result.resumed_from_step >= cfg.stop_after_steps &&
                      step + 1 < total;
    if (stop || std::chrono::duration<double>(std::chrono::steady_clock::now() - last_ckpt).count() >=
                    cfg.checkpoint_seconds) {
      ++step;  // the checkpoint holds the state after this step
      write_checkpoint();
      --step;
      last_ckpt = std::chrono::steady_clock::now();
    }
    if (stop) {
      result.steps = step + 1;
      result.epoch_loss = epoch_loss;
      result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return result;
    }
  }
  result.steps = total;
  result.epoch_loss = epoch_loss;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.finished = true;
  // only what the weights depend on: no folder, time or thread count (DemosCommand)
  TrainConfig canonical = cfg;
  canonical.suite = demos.suite;
  file.training = {{"config", WithoutPaths(canonical)},
                   {"demos", demos.recipe},
                   {"demos_command", DemosCommand(demos.recipe)},
                   {"command", TrainCommand(canonical)},
                   {"epoch_loss", epoch_loss},
                   {"steps", total},
                   {"samples_per_epoch", n},
                   {"demonstrations", demos.episodes.size()}};
  if (!demos.more_recipes.empty()) {
    json cmds = json::array();
    for (size_t i = 0; i < demos.more_recipes.size(); ++i)
      cmds.push_back(DemosCommand(demos.more_recipes[i], std::string("DEMOS").append(std::to_string(i + 2))));
    file.training["more_demos"] = demos.more_recipes;
    file.training["more_demos_commands"] = cmds;
  }
  if (init) {
    // what was fine-tuned: its weights' hash (LearnedPolicy::WeightsHash) and how it was made,
    // from which demonstrations (a fine-tune onto other images names both folders' commands)
    file.training["init"] = {{"weights_hash", init_hash},
                             {"command", init->training.value("command", std::string())},
                             {"demos_command", init->training.value("demos_command", std::string())},
                             {"demos_hash", init->demos_hash}};
  }
  SavePolicy(cfg.out, file);
  std::filesystem::remove(ckpt);
  return result;
}

}  // namespace fdb::policies::learned
