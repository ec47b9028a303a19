// A minimal Protocol Buffers encoder, enough to write an ONNX model: the wire
// format's varint (type 0), 32-bit (type 5) and length-delimited (type 2)
// fields, each field written as its key (field number << 3 | wire type)
// followed by its value. Nested messages are encoded into their own writer
// and added as bytes. Field numbers are the caller's (onnx_export.cpp cites
// onnx.proto's). Signed values are written as protobuf's int32/int64 are:
// the two's complement, as a 10-byte varint when negative.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace recoil::deploy {

class ProtoWriter {
 public:
  void varint(uint32_t field, uint64_t value) {
    key(field, 0);
    raw_varint(value);
  }
  void int64(uint32_t field, int64_t value) { varint(field, static_cast<uint64_t>(value)); }
  void float32(uint32_t field, float value) {
    key(field, 5);
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    for (int byte = 0; byte < 4; ++byte) bytes_.push_back(static_cast<char>((bits >> (8 * byte)) & 0xff));
  }
  void bytes(uint32_t field, std::string_view data) {
    key(field, 2);
    raw_varint(data.size());
    bytes_.append(data);
  }
  void message(uint32_t field, const ProtoWriter& nested) { bytes(field, nested.bytes_); }

  const std::string& data() const { return bytes_; }

 private:
  void key(uint32_t field, uint32_t wire_type) { raw_varint((static_cast<uint64_t>(field) << 3) | wire_type); }
  void raw_varint(uint64_t value) {
    while (value >= 0x80) {
      bytes_.push_back(static_cast<char>((value & 0x7f) | 0x80));
      value >>= 7;
    }
    bytes_.push_back(static_cast<char>(value));
  }
  std::string bytes_;
};

}  // namespace recoil::deploy
