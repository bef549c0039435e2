// What a learned policy's network reads, built the same way in training and at run time:
// camera images as [-1, 1] CHW floats, the instruction as word ids of the policy's vocabulary,
// and the random-shift / colour-jitter augmentation that only training uses (STYLE.md 14:
// the augmentation is its own piece).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/random.h"

namespace fdb::policies::learned {

// Lower-case words of a text: runs of letters and digits.
std::vector<std::string> Words(const std::string& text);
// The vocabulary of a set of texts: "<unk>" first, then every word once, sorted.
std::vector<std::string> BuildVocab(const std::vector<std::string>& texts);
// Word ids of a text under vocab (unknown words -> 0); an empty text gives {0}.
std::vector<int32_t> WordIds(const std::vector<std::string>& vocab, const std::string& text);

// Random shift (DrQ, LIBERO): pad by `pad` pixels replicating the border, crop back at
// (dx, dy) in [0, 2 pad]; dx = dy = pad is the identity.
struct Shift {
  int dx = 0, dy = 0;
};
// Brightness / contrast jitter: x' = (x - mean) * contrast + mean + brightness (in [-1, 1] units).
struct Jitter {
  float brightness = 0.f, contrast = 1.f;
};
struct Augment {
  int pad = 0;            // 0: no shift
  bool jitter = false;
  // one draw per image, from rng in a fixed order
  void Draw(core::Rng& rng, Shift* shift, Jitter* jitter_out) const;
};

// An RGB image (size x size, rows top to bottom, HWC uint8) to 3 * size * size floats in CHW
// order with values 2 v / 255 - 1, shifted (with `pad`) and jittered.
void ImageToInput(const uint8_t* hwc, int size, float* chw, int pad = 0, Shift shift = {},
                  Jitter jitter = {});

}  // namespace fdb::policies::learned
