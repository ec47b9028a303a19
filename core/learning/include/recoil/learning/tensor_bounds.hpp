// A tensor read from a file may describe more elements than its storage
// holds: libtorch's archive reader does not check a tensor's sizes against
// its data (found by tests/fuzz). Every tensor the readers touch is checked
// with this before its data is read.
#pragma once

#include <torch/types.h>

namespace recoil::learning {

// True if every element the tensor's sizes, strides and offset reach lies
// inside its storage.
inline bool storage_covers(const torch::Tensor& t) {
  if (!t.defined()) return false;
  if (t.numel() == 0) return true;
  if (!t.has_storage() || t.storage_offset() < 0) return false;
  int64_t last = t.storage_offset();
  for (int64_t d = 0; d < t.dim(); ++d) {
    if (t.stride(d) < 0) return false;
    last += (t.size(d) - 1) * t.stride(d);
  }
  return static_cast<uint64_t>(last + 1) * static_cast<uint64_t>(t.element_size()) <= t.storage().nbytes();
}

}  // namespace recoil::learning
