// Values appended to and read from a byte record in the machine's own byte
// order: the state snapshot (state_snapshot.cpp, which records the order it
// was written in) and the environment's list of ended episodes in it
// (vec_env_state.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace recoil::byte_record {

inline void append(std::vector<uint8_t>& out, const void* data, size_t size) {
  if (size == 0) return;
  const size_t at = out.size();
  out.resize(at + size);
  std::memcpy(out.data() + at, data, size);
}

template <class T>
void put(std::vector<uint8_t>& out, T value) {
  append(out, &value, sizeof value);
}

// The T at byte `at`; the caller checks that it is inside `bytes`.
template <class T>
T get(std::span<const uint8_t> bytes, size_t at) {
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  return value;
}

}  // namespace recoil::byte_record
