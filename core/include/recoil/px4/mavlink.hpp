// MAVLink 2, our own encoder and decoder (https://mavlink.io/en/guide/serialization.html).
//
// A frame: 0xFD, payload length, incompatibility flags, compatibility flags,
// sequence, system id, component id, 24-bit message id (little endian), the
// payload, the X.25 CRC (over everything after 0xFD, then the message's
// CRC_EXTRA byte), and with incompatibility flag 0x01 a 13-byte signature.
// The payload holds the fields sorted by element size, largest first (stable:
// equal sizes keep their order in the definition), then the extension fields
// in definition order; trailing zero bytes are cut on sending (at least one
// byte stays) and filled back on receiving.
//
// The messages known here are those of core/src/px4/mavlink_messages.xml
// (PX4's simulator interface); a frame of any other id is skipped whole.
// Signed frames are accepted and their signature is not checked.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace recoil::px4::mavlink {

inline constexpr uint8_t kMagicV2 = 0xFD;
inline constexpr uint8_t kIncompatSigned = 0x01;
inline constexpr size_t kHeaderBytes = 10;  // magic .. msgid
inline constexpr size_t kSignatureBytes = 13;
inline constexpr size_t kMaxPayloadBytes = 255;

enum class FieldType : uint8_t { u8, i8, u16, i16, u32, i32, u64, i64, f32, f64, ch };
// Bytes of one element.
size_t type_size(FieldType type);
// The C name MAVLink's XML uses ("uint8_t", "float", "char").
std::string_view type_name(FieldType type);

struct FieldDef {
  const char* name;
  FieldType type;
  uint8_t array_length;  // 1 for a scalar
  bool extension;        // after <extensions/>: not in CRC_EXTRA, not reordered
};

struct MessageDef {
  uint32_t id;
  const char* name;
  std::span<const FieldDef> fields;  // in the definition's order
  uint8_t crc_extra;                 // as tabulated; compute_crc_extra() derives it
};

// Every known message, by id.
std::span<const MessageDef> messages();
const MessageDef* find_message(uint32_t id);
const MessageDef& message(std::string_view name);  // throws std::out_of_range

// X.25 (CRC-16/MCRF4XX) accumulated over `bytes`, from `crc`.
uint16_t x25_crc(std::span<const uint8_t> bytes, uint16_t crc = 0xFFFF);
// CRC_EXTRA from the definition: the CRC of "NAME " and, for each
// non-extension field in wire order, "type name " and (arrays) the length
// byte, folded to 8 bits (low byte ^ high byte).
uint8_t compute_crc_extra(const MessageDef& def);
// The fields in wire order (indices into def.fields).
std::vector<size_t> wire_order(const MessageDef& def);
// Payload bytes without truncation (extensions included).
size_t full_payload_size(const MessageDef& def);

// One message's field values. Numbers are held as double: exact for every
// type up to 2^53 (time_usec in µs: 285 years). char arrays are text.
class Message {
 public:
  explicit Message(const MessageDef& def);  // every field zero
  const MessageDef& def() const { return *def_; }
  void set(std::string_view field, double value, size_t index = 0);
  double get(std::string_view field, size_t index = 0) const;
  void set_text(std::string_view field, std::string_view text);  // cut to the array length
  std::string text(std::string_view field) const;                 // up to the first NUL
  // All values in the definition's field order, arrays expanded.
  const std::vector<double>& values() const { return values_; }

  std::vector<uint8_t> encode_payload() const;  // truncated
  // Zero-fills a short payload; throws std::invalid_argument if it is longer than the message.
  static Message decode_payload(const MessageDef& def, std::span<const uint8_t> payload);

 private:
  size_t field_index(std::string_view field) const;
  size_t slot(std::string_view field, size_t index) const;
  const MessageDef* def_;
  std::vector<size_t> offset_;  // per field: first index into values_
  std::vector<double> values_;
};

struct FrameHeader {
  uint8_t sequence = 0, system_id = 1, component_id = 1;
};

// A whole MAVLink 2 frame, unsigned.
std::vector<uint8_t> encode_frame(const Message& message, const FrameHeader& header);

// What the parser found in the byte stream.
struct Received {
  enum class Kind {
    message,        // a known message with a good CRC
    unknown,        // a well-formed frame of an unknown message id (skipped; its CRC cannot be checked)
    bad_crc,        // a known message whose CRC does not match
    bad_length,     // a known message whose payload is longer than its definition
    garbage,        // bytes that do not start a MAVLink 2 frame (skipped up to the next 0xFD)
  } kind;
  FrameHeader header;
  uint32_t message_id = 0;
  size_t skipped_bytes = 0;        // garbage: how many
  bool is_signed = false;
  std::optional<Message> message;  // for Kind::message
};

// Splits a byte stream into frames. feed() the bytes as they come, then take
// next() until it returns nothing (it needs more bytes).
class FrameParser {
 public:
  void feed(std::span<const uint8_t> bytes);
  std::optional<Received> next();
  size_t buffered() const { return buffer_.size() - start_; }

 private:
  std::vector<uint8_t> buffer_;
  size_t start_ = 0;
};

std::string_view kind_name(Received::Kind kind);

}  // namespace recoil::px4::mavlink
