#include "policies/learned/inputs.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "core/error.h"

namespace fdb::policies::learned {

std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : text) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (std::isalnum(u)) {
      cur += static_cast<char>(std::tolower(u));
    } else if (!cur.empty()) {
      out.push_back(std::move(cur));
      cur.clear();
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  return out;
}

std::vector<std::string> BuildVocab(const std::vector<std::string>& texts) {
  std::set<std::string> words;
  for (const std::string& t : texts)
    for (std::string& w : Words(t)) words.insert(std::move(w));
  std::vector<std::string> vocab{"<unk>"};
  vocab.insert(vocab.end(), words.begin(), words.end());
  return vocab;
}

std::vector<int32_t> WordIds(const std::vector<std::string>& vocab, const std::string& text) {
  std::vector<int32_t> ids;
  for (const std::string& w : Words(text)) {
    // vocab[1..] is sorted
    const auto it = std::lower_bound(vocab.begin() + 1, vocab.end(), w);
    ids.push_back(it != vocab.end() && *it == w ? static_cast<int32_t>(it - vocab.begin()) : 0);
  }
  if (ids.empty()) ids.push_back(0);
  return ids;
}

void Augment::Draw(core::Rng& rng, Shift* shift, Jitter* jitter_out) const {
  *shift = {pad, pad};
  *jitter_out = {};
  if (pad > 0) {
    shift->dx = rng.UniformInt(0, 2 * pad);
    shift->dy = rng.UniformInt(0, 2 * pad);
  }
  if (jitter) {
    jitter_out->brightness = static_cast<float>(rng.Uniform(-0.2, 0.2));
    jitter_out->contrast = static_cast<float>(rng.Uniform(0.8, 1.2));
  }
}

void ImageToInput(const uint8_t* hwc, int size, float* chw, int pad, Shift shift, Jitter jitter) {
  FDB_CHECK(size > 0 && pad >= 0 && shift.dx >= 0 && shift.dx <= 2 * pad && shift.dy >= 0 &&
            shift.dy <= 2 * pad);
  const int64_t plane = int64_t(size) * size;
  const float scale = 2.f / 255.f;
  for (int y = 0; y < size; ++y) {
    const int sy = std::clamp(y + shift.dy - pad, 0, size - 1);
    for (int x = 0; x < size; ++x) {
      const int sx = std::clamp(x + shift.dx - pad, 0, size - 1);
      const uint8_t* px = hwc + 3 * (int64_t(sy) * size + sx);
      for (int c = 0; c < 3; ++c) chw[c * plane + int64_t(y) * size + x] = px[c] * scale - 1.f;
    }
  }
  if (jitter.brightness != 0.f || jitter.contrast != 1.f) {
    for (int c = 0; c < 3; ++c) {
      float* p = chw + c * plane;
      double sum = 0;
      for (int64_t i = 0; i < plane; ++i) sum += p[i];
      const float mean = static_cast<float>(sum / double(plane));
      for (int64_t i = 0; i < plane; ++i)
        p[i] = std::clamp((p[i] - mean) * jitter.contrast + mean + jitter.brightness, -1.f, 1.f);
    }
  }
}

}  // namespace fdb::policies::learned
