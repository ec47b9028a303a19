#include "recoil/core/state_snapshot.hpp"

#include <limits>

#include "byte_record.hpp"

namespace recoil {

namespace {

constexpr uint32_t kByteOrderMark = 0x01020304u;

using byte_record::append;
using byte_record::get;
using byte_record::put;

}  // namespace

uint64_t fnv1a64(const void* data, size_t size, uint64_t hash) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 0x100000001b3ull;
  return hash;
}

const char* snapshot_type_name(uint8_t type) {
  switch (type) {
    case kSnapshotBytes: return "byte";
    case kSnapshotU32: return "uint32";
    case kSnapshotU64: return "uint64";
    case kSnapshotF32: return "float32";
    case kSnapshotF64: return "float64";
  }
  return "unknown-type";
}

void SnapshotWriter::add_raw(std::string_view name, uint8_t type, uint8_t element_size, const void* data, size_t count) {
  put(payload_, static_cast<uint32_t>(name.size()));
  append(payload_, name.data(), name.size());
  put(payload_, type);
  put(payload_, element_size);
  put(payload_, static_cast<uint64_t>(count));
  append(payload_, data, count * element_size);
}

std::vector<uint8_t> SnapshotWriter::finish(uint64_t model_hash) const {
  // Filled with memcpy at fixed offsets (vector::insert of a few bytes trips
  // GCC 12's -Wstringop-overflow).
  std::vector<uint8_t> out(kSnapshotHeaderSize + payload_.size());
  auto at = [&](size_t offset, const auto& value) { std::memcpy(out.data() + offset, &value, sizeof value); };
  std::memcpy(out.data(), kSnapshotMagic, sizeof kSnapshotMagic);
  at(8, kSnapshotFormatVersion);
  at(12, kByteOrderMark);
  at(16, model_hash);
  at(24, static_cast<uint64_t>(payload_.size()));
  at(32, fnv1a64(payload_.data(), payload_.size()));
  if (!payload_.empty()) std::memcpy(out.data() + kSnapshotHeaderSize, payload_.data(), payload_.size());
  return out;
}

SnapshotReader::SnapshotReader(std::span<const uint8_t> bytes) {
  if (bytes.size() < kSnapshotHeaderSize)
    throw SnapshotError("not a recoil state snapshot: " + std::to_string(bytes.size()) + " bytes, shorter than its " +
                        std::to_string(kSnapshotHeaderSize) + "-byte header");
  if (std::memcmp(bytes.data(), kSnapshotMagic, sizeof kSnapshotMagic) != 0)
    throw SnapshotError("not a recoil state snapshot (it does not start with 'RECOILST')");
  const auto version = get<uint32_t>(bytes, 8);
  if (get<uint32_t>(bytes, 12) != kByteOrderMark)
    throw SnapshotError("state snapshot written on a machine of another byte order");
  if (version != kSnapshotFormatVersion)
    throw SnapshotError("state snapshot format version " + std::to_string(version) + ", this build reads version " +
                        std::to_string(kSnapshotFormatVersion));
  model_hash_ = get<uint64_t>(bytes, 16);
  const auto payload_size = get<uint64_t>(bytes, 24);
  const uint64_t present = bytes.size() - kSnapshotHeaderSize;
  if (payload_size > present)
    throw SnapshotError("truncated state snapshot: " + std::to_string(present) + " of its " +
                        std::to_string(payload_size) + " payload bytes are present");
  if (payload_size < present)
    throw SnapshotError("state snapshot has " + std::to_string(present - payload_size) +
                        " bytes after its payload (two snapshots joined, or a corrupt size)");
  payload_ = bytes.subspan(kSnapshotHeaderSize);
  if (fnv1a64(payload_.data(), payload_.size()) != get<uint64_t>(bytes, 32))
    throw SnapshotError("corrupt state snapshot: its payload does not match its checksum");
}

std::span<const uint8_t> SnapshotReader::next_raw(std::string_view name, uint8_t type, uint8_t element_size,
                                                  size_t count) {
  const std::string where = "state snapshot record " + std::to_string(record_) + " (expected '" + std::string(name) + "')";
  auto need = [&](uint64_t n) {
    if (n > payload_.size() - at_) throw SnapshotError(where + ": the payload ends inside it");
  };
  need(4);
  const auto name_size = get<uint32_t>(payload_, at_);
  at_ += 4;
  need(name_size);
  const std::string_view found(reinterpret_cast<const char*>(payload_.data() + at_), name_size);
  at_ += name_size;
  if (found != name) throw SnapshotError(where + ": found '" + std::string(found) + "'");
  need(10);
  const uint8_t found_type = payload_[at_], found_size = payload_[at_ + 1];
  const auto found_count = get<uint64_t>(payload_, at_ + 2);
  at_ += 10;
  if (found_type != type || found_size != element_size)
    throw SnapshotError(where + ": holds " + snapshot_type_name(found_type) + " values, expected " +
                        snapshot_type_name(type));
  if (count != kAnyCount && found_count != count)
    throw SnapshotError(where + ": holds " + std::to_string(found_count) + " values, this environment has " +
                        std::to_string(count));
  if (found_count > std::numeric_limits<uint64_t>::max() / element_size) throw SnapshotError(where + ": corrupt size");
  need(found_count * element_size);
  const std::span<const uint8_t> data = payload_.subspan(at_, found_count * element_size);
  at_ += data.size();
  ++record_;
  return data;
}

void SnapshotReader::finish() const {
  if (at_ != payload_.size())
    throw SnapshotError("state snapshot holds " + std::to_string(payload_.size() - at_) +
                        " bytes past its last expected record");
}

}  // namespace recoil
