// An RGB image as the renderer produces it and a policy perceives it; free of MuJoCo types.
#pragma once

#include <cstdint>
#include <vector>

namespace fdb::sim {

// RGB, 8 bits per channel, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  const uint8_t* pixel(int x, int y) const { return rgb.data() + 3 * (y * width + x); }
};

// Multisamples per pixel of a rendered image (sim::MakeOsMesaRenderer, Policy::ImageSamples):
// kSceneSamples takes the scene's own <visual><quality offsamples> (MuJoCo's 4), else 0 (none)
// to kMaxSamples.
inline constexpr int kSceneSamples = -1;
inline constexpr int kMaxSamples = 16;
inline constexpr bool ValidSamples(int samples) {
  return samples == kSceneSamples || (samples >= 0 && samples <= kMaxSamples);
}

}  // namespace fdb::sim
