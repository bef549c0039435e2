#include "nn/params.h"

#include "core/error.h"

namespace fdb::nn {

Slot ParamLayout::Add(const std::string& name, int rows, int cols) {
  FDB_CHECK(rows > 0 && cols > 0);
  size_ = (size_ + 15) / 16 * 16;
  Slot s{name, size_, rows, cols};
  size_ += s.size();
  slots_.push_back(s);
  return s;
}

}  // namespace fdb::nn
