#include "core/episode.h"

#include <array>
#include <string>

#include "core/error.h"

namespace fdb::core {

int Episode::SampleStats::Column(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return int(i);
  return -1;
}

int64_t TensorF::size() const {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

namespace {

// C-order offset of `index` into a tensor of `shape`; aborts on a rank or bounds mismatch
int64_t Offset(const std::vector<int64_t>& shape, std::initializer_list<int64_t> index) {
  FDB_CHECK_MSG(index.size() == shape.size(), "TensorF::at: index rank " +
                                                  std::to_string(index.size()) + " != rank " +
                                                  std::to_string(shape.size()));
  int64_t offset = 0;
  size_t axis = 0;
  for (int64_t i : index) {
    FDB_CHECK_MSG(i >= 0 && i < shape[axis],
                  "TensorF::at: index " + std::to_string(i) + " out of range [0, " +
                      std::to_string(shape[axis]) + ") on axis " + std::to_string(axis));
    offset = offset * shape[axis] + i;
    ++axis;
  }
  return offset;
}

constexpr std::array<std::pair<FailureType, const char*>, 7> kFailureNames = {{
    {FailureType::kNone, "none"},
    {FailureType::kDrop, "drop"},
    {FailureType::kWrongObject, "wrong-object"},
    {FailureType::kCollision, "collision"},
    {FailureType::kStuck, "stuck"},
    {FailureType::kGoalViolation, "goal-violation"},
    {FailureType::kOther, "other"},
}};

}  // namespace

float& TensorF::at(std::initializer_list<int64_t> index) {
  const int64_t off = Offset(shape, index);
  FDB_CHECK(off < static_cast<int64_t>(data.size()));
  return data[static_cast<size_t>(off)];
}

float TensorF::at(std::initializer_list<int64_t> index) const {
  const int64_t off = Offset(shape, index);
  FDB_CHECK(off < static_cast<int64_t>(data.size()));
  return data[static_cast<size_t>(off)];
}

const char* FailureTypeName(FailureType t) {
  for (const auto& [type, name] : kFailureNames) {
    if (type == t) return name;
  }
  detail::CheckFailed("known FailureType", __FILE__, __LINE__,
                      "value " + std::to_string(static_cast<int>(t)));
}

FailureType ParseFailureType(const std::string& name) {
  for (const auto& [type, n] : kFailureNames) {
    if (name == n) return type;
  }
  std::string known;
  for (const auto& [type, n] : kFailureNames) known += std::string(known.empty() ? "" : ", ") + n;
  throw Error("unknown failure type '" + name + "' (known: " + known + ")");
}

}  // namespace fdb::core
