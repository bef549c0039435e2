// Off-screen rendering behind an interface with a null backend (STYLE.md 12): OSMesa (software
// GL, no display, no GPU) with MuJoCo's renderer, or nothing when video is off.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/image.h"

namespace fdb::sim {

class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual bool enabled() const = 0;
  // Renders the named camera of the model for the state in d into out (resized as needed).
  virtual void Render(const mjModel* m, const mjData* d, const std::string& camera, Image* out) = 0;
  // multisamples per pixel of the images it renders (0: none; NullRenderer: 0)
  virtual int Samples() const { return 0; }
};

// Renders nothing; Render() leaves out empty. For runs without video and for tests.
class NullRenderer final : public Renderer {
 public:
  bool enabled() const override { return false; }
  void Render(const mjModel*, const mjData*, const std::string&, Image* out) override {
    *out = Image{};
  }
};

// An OSMesa context and MuJoCo render context of width x height for model m. One renderer
// belongs to one thread at a time (it makes its context current on each Render call). The
// renderers of a process take turns in GL (one lock around making, rendering and freeing):
// llvmpipe crashed under two threads rendering at once (sim/render.cc).
// Throws fdb::Error when the context cannot be created or the model's offscreen buffer
// (<visual><global offwidth offheight>) is smaller than the requested size.
//
// Mesa's llvmpipe rasterises on a pool of its own threads by default, one per core. Our images
// are small (two 64-pixel cameras a step) and collection already runs one episode per core, so
// that pool only adds hand-offs and spinning: the first renderer of a process sets
// LP_NUM_THREADS=0 (rasterise on the calling thread) unless the environment already names a
// value. The pixels do not depend on it (llvmpipe's tiles are independent); the time does:
// `fdbench collect --suite libero10 --policy openvla-bc --episodes 4 --jobs 2`, AMD EPYC, alone,
// 122.0 s with Mesa's pool, 89.5 s without, byte-identical datasets.
//
// samples: multisamples per pixel; -1 (kSceneSamples) takes the model's own <visual><quality
// offsamples> (MuJoCo's default 4, which every scene here keeps). Multisampling is most of a
// small image's cost under llvmpipe (BM_RenderObservationCameras: 6.91 against 2.47 ms a pair
// of 64-pixel cameras, AMD EPYC Zen 5), and it changes the pixels, so a learned policy records
// the count it was trained with (policies::Policy::ImageSamples) and is rendered with it.
void PrepareSoftwareRenderer();
std::unique_ptr<Renderer> MakeOsMesaRenderer(const mjModel* m, int width = 256, int height = 256,
                                             int samples = kSceneSamples);
// the multisample count a renderer made with `samples` for model m uses
int EffectiveSamples(const mjModel* m, int samples);

// Pixel (column, row from the top) where a world point projects in a fixed camera, for
// tests and overlays; returns false when the point is behind the camera.
bool ProjectToPixel(const mjModel* m, const mjData* d, const std::string& camera,
                    const double world[3], int width, int height, double* col, double* row);

}  // namespace fdb::sim
