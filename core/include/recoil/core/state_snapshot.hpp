// The byte format of an environment's state snapshot (VecEnv::snapshot).
//
//   header (40 bytes, host byte order)
//     magic            8 bytes  "RECOILST"
//     format_version   u32      kSnapshotFormatVersion
//     byte_order       u32      0x01020304 as written (another value: written elsewhere)
//     model_hash       u64      FNV-1a 64 of the model description (VecEnv::model_description)
//     payload_size     u64      bytes after the header
//     payload_fnv1a64  u64      FNV-1a 64 of the payload
//   payload: records, in the order the writer put them
//     name_size u32, name, type u8 (kSnapshot*), element_size u8, count u64, count * element_size bytes
//
// The reader refuses, with a message saying which: a short or truncated
// buffer, another magic or version, another byte order, trailing bytes, a
// payload that does not match its checksum, a record of another name, type
// or size than expected. It knows nothing about VecEnv; the environment
// decides what the records are (vec_env_snapshot.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace recoil {

inline constexpr char kSnapshotMagic[8] = {'R', 'E', 'C', 'O', 'I', 'L', 'S', 'T'};
inline constexpr uint32_t kSnapshotFormatVersion = 3;  // 2: the real airframe, the action latency, their stream; 3: the mission, the tank, each disturbance's stated shot
inline constexpr size_t kSnapshotHeaderSize = 40;

class SnapshotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// FNV-1a, 64 bit: integrity and identity checks, not cryptographic.
uint64_t fnv1a64(const void* data, size_t size, uint64_t hash = 0xcbf29ce484222325ull);

// Type tags of the records.
enum SnapshotType : uint8_t { kSnapshotBytes = 1, kSnapshotU32 = 2, kSnapshotU64 = 3, kSnapshotF32 = 4, kSnapshotF64 = 5 };

template <class T>
constexpr SnapshotType snapshot_type() {
  if constexpr (std::is_same_v<T, float>) return kSnapshotF32;
  else if constexpr (std::is_same_v<T, double>) return kSnapshotF64;
  else if constexpr (std::is_same_v<T, uint32_t>) return kSnapshotU32;
  else if constexpr (std::is_same_v<T, uint64_t>) return kSnapshotU64;
  else {
    static_assert(sizeof(T) == 1 && std::is_trivially_copyable_v<T>, "snapshot records hold numbers or bytes");
    return kSnapshotBytes;
  }
}

const char* snapshot_type_name(uint8_t type);

class SnapshotWriter {
 public:
  template <class T>
  void add(std::string_view name, const T* values, size_t count) {
    add_raw(name, snapshot_type<T>(), sizeof(T), values, count);
  }
  template <class T>
  void add(std::string_view name, const std::vector<T>& values) {
    add(name, values.data(), values.size());
  }
  // The complete snapshot: header, then the records added so far.
  std::vector<uint8_t> finish(uint64_t model_hash) const;

 private:
  void add_raw(std::string_view name, uint8_t type, uint8_t element_size, const void* data, size_t count);
  std::vector<uint8_t> payload_;
};

// A checked view of a snapshot; the bytes must outlive it.
class SnapshotReader {
 public:
  // Checks the header, the size and the checksum.
  explicit SnapshotReader(std::span<const uint8_t> bytes);
  uint64_t model_hash() const { return model_hash_; }

  // The next record, which must be `name`, of T, and hold `count` values
  // (any count if kAnyCount). The bytes are not aligned: copy them out.
  static constexpr size_t kAnyCount = static_cast<size_t>(-1);
  template <class T>
  std::span<const uint8_t> next(std::string_view name, size_t count) {
    return next_raw(name, snapshot_type<T>(), sizeof(T), count);
  }
  // Throws if records are left over.
  void finish() const;

 private:
  std::span<const uint8_t> next_raw(std::string_view name, uint8_t type, uint8_t element_size, size_t count);
  std::span<const uint8_t> payload_;
  size_t at_ = 0;
  uint32_t record_ = 0;
  uint64_t model_hash_ = 0;
};

// Copies a record's bytes into a vector of the same size.
template <class T>
void copy_record(std::span<const uint8_t> bytes, std::vector<T>& out) {
  if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
}

}  // namespace recoil
