// FNV-1a, 64 bit: a cheap fingerprint for integrity checks of saved files and
// of the environments' state (not cryptographic; it catches corruption).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace recoil::learning {

class Fnv1a64 {
 public:
  void add_bytes(const void* data, size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) hash_ = (hash_ ^ bytes[i]) * 0x100000001b3ull;
  }
  template <class T>
  void add(const std::vector<T>& values) {
    add_bytes(values.data(), values.size() * sizeof(T));
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 0xcbf29ce484222325ull;
};

}  // namespace recoil::learning
