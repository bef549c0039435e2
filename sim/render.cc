#include "sim/render.h"

#include <GL/osmesa.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "core/error.h"

namespace fdb::sim {

namespace {

// Every call into OSMesa and MuJoCo's GL renderer, from any renderer on any thread, holds this
// lock. All of a process's OSMesa contexts share one llvmpipe screen, and rendering from two
// threads at once crashed it: Paper.Tiny's collection segfaulted inside mjr_render while the
// other worker waited in mjr_readPixels (1 run in 3 of the preset on an oversubscribed machine,
// Mesa 22.3.6, LP_NUM_THREADS=0). Only the GL part is held: the scene update and the row flip run
// outside it, so two workers still overlap everything but the rasterising. Its cost, measured
// (`fdbench collect --suite libero10 --policy openvla-bc --episodes 2 --jobs 2`, its own
// "collected ... in" time, AMD EPYC Zen 5, alone, 3 runs each): 25.5 s against 23.5 s, 9 %.
std::mutex& GlMutex() {
  static std::mutex mu;
  return mu;
}

int CameraId(const mjModel* m, const std::string& camera) {
  int id = mj_name2id(m, mjOBJ_CAMERA, camera.c_str());
  if (id < 0) throw Error("model has no camera named '" + camera + "'");
  return id;
}

class OsMesaRenderer final : public Renderer {
 public:
  OsMesaRenderer(const mjModel* m, int width, int height, int samples)
      : width_(width), height_(height), samples_(EffectiveSamples(m, samples)),
        buffer_(static_cast<size_t>(width) * height * 4) {
    if (m->vis.global.offwidth < width || m->vis.global.offheight < height) {
      throw Error("model's offscreen buffer " + std::to_string(m->vis.global.offwidth) + "x" +
                  std::to_string(m->vis.global.offheight) + " is smaller than the requested " +
                  std::to_string(width) + "x" + std::to_string(height));
    }
    // mjr_makeContext sizes its multisampled buffer from the model; the model may be shared by
    // other threads' renderers, so a copy carries another count (the context keeps nothing of
    // the model but what it uploads)
    std::unique_ptr<mjModel, void (*)(mjModel*)> copy(nullptr, mj_deleteModel);
    if (samples_ != m->vis.quality.offsamples) {
      copy.reset(mj_copyModel(nullptr, m));
      if (!copy) throw Error("cannot copy the model for a renderer of " + std::to_string(samples_) + " samples");
      copy->vis.quality.offsamples = samples_;
    }
    mjv_defaultScene(&scene_);
    mjv_defaultOption(&option_);
    mjv_defaultCamera(&camera_);
    mjr_defaultContext(&context_);
    const std::lock_guard<std::mutex> hold(GlMutex());
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (!ctx_) throw Error("cannot create an OSMesa context");
    if (!Current()) {
      OSMesaDestroyContext(ctx_);
      throw Error("cannot make the OSMesa context current");
    }
    mjr_makeContext(copy ? copy.get() : m, &context_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &context_);
    if (context_.currentBuffer != mjFB_OFFSCREEN) {
      mjr_freeContext(&context_);
      OSMesaDestroyContext(ctx_);
      throw Error("offscreen buffer not supported");
    }
    mjv_makeScene(m, &scene_, 2000);
  }

  ~OsMesaRenderer() override {
    mjv_freeScene(&scene_);
    const std::lock_guard<std::mutex> hold(GlMutex());
    if (Current()) mjr_freeContext(&context_);
    OSMesaDestroyContext(ctx_);
  }

  bool enabled() const override { return true; }
  int Samples() const override { return samples_; }

  void Render(const mjModel* m, const mjData* d, const std::string& camera, Image* out) override {
    camera_.type = mjCAMERA_FIXED;
    camera_.fixedcamid = CameraId(m, camera);
    // mjv_updateScene takes a mutable mjData but only reads it (and uses no GL)
    mjv_updateScene(m, const_cast<mjData*>(d), &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
    mjrRect viewport = {0, 0, width_, height_};
    flipped_.resize(static_cast<size_t>(width_) * height_ * 3);
    {
      const std::lock_guard<std::mutex> hold(GlMutex());
      MakeCurrent();
      mjr_render(viewport, &scene_, &context_);
      mjr_readPixels(flipped_.data(), nullptr, viewport, &context_);
    }
    out->width = width_;
    out->height = height_;
    out->rgb.resize(flipped_.size());
    const size_t row = static_cast<size_t>(width_) * 3;
    for (int y = 0; y < height_; ++y) {  // GL rows come bottom-up
      std::memcpy(out->rgb.data() + y * row, flipped_.data() + (height_ - 1 - y) * row, row);
    }
  }

 private:
  // binds the context to this thread (callers hold GlMutex)
  bool Current() { return OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_); }
  void MakeCurrent() {
    if (!Current()) throw Error("cannot make the OSMesa context current");
  }

  int width_, height_, samples_;
  std::vector<unsigned char> buffer_;
  std::vector<unsigned char> flipped_;
  OSMesaContext ctx_ = nullptr;
  mjvScene scene_;
  mjvOption option_;
  mjvCamera camera_;
  mjrContext context_;
};

}  // namespace

void PrepareSoftwareRenderer() {
  static std::once_flag once;
  // llvmpipe reads it when OSMesa creates its screen, with the first context of the process
  std::call_once(once, [] { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); });
}

int EffectiveSamples(const mjModel* m, int samples) {
  if (samples == kSceneSamples) return m->vis.quality.offsamples;
  if (!ValidSamples(samples)) {
    throw Error("renderer: multisamples must be " + std::to_string(kSceneSamples) + " (the scene's) or in [0, " +
                std::to_string(kMaxSamples) + "], got " + std::to_string(samples));
  }
  return samples;
}

std::unique_ptr<Renderer> MakeOsMesaRenderer(const mjModel* m, int width, int height, int samples) {
  PrepareSoftwareRenderer();
  return std::make_unique<OsMesaRenderer>(m, width, height, samples);
}

bool ProjectToPixel(const mjModel* m, const mjData* d, const std::string& camera,
                    const double world[3], int width, int height, double* col, double* row) {
  const int id = CameraId(m, camera);
  const double* cp = d->cam_xpos + 3 * id;
  const double* cr = d->cam_xmat + 9 * id;  // columns are the camera axes in world frame
  double rel[3] = {world[0] - cp[0], world[1] - cp[1], world[2] - cp[2]};
  double xc = cr[0] * rel[0] + cr[3] * rel[1] + cr[6] * rel[2];
  double yc = cr[1] * rel[0] + cr[4] * rel[1] + cr[7] * rel[2];
  double zc = cr[2] * rel[0] + cr[5] * rel[1] + cr[8] * rel[2];
  if (zc >= 0) return false;  // MuJoCo cameras look along their -z axis
  const double fovy = m->cam_fovy[id] * M_PI / 180.0;
  const double f = 0.5 * height / std::tan(0.5 * fovy);
  *col = 0.5 * width + f * xc / -zc;
  *row = 0.5 * height - f * yc / -zc;
  return true;
}

}  // namespace fdb::sim
