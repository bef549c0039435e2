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

}  // namespace fdb::sim
