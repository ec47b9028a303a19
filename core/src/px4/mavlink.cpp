// MAVLink 2 framing, CRC and payload codec (recoil/px4/mavlink.hpp). The
// message table is mavlink_messages.cpp.
#include "recoil/px4/mavlink.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace recoil::px4::mavlink {

size_t type_size(FieldType type) {
  switch (type) {
    case FieldType::u8: case FieldType::i8: case FieldType::ch: return 1;
    case FieldType::u16: case FieldType::i16: return 2;
    case FieldType::u32: case FieldType::i32: case FieldType::f32: return 4;
    case FieldType::u64: case FieldType::i64: case FieldType::f64: return 8;
  }
  return 0;
}

std::string_view type_name(FieldType type) {
  switch (type) {
    case FieldType::u8: return "uint8_t";
    case FieldType::i8: return "int8_t";
    case FieldType::u16: return "uint16_t";
    case FieldType::i16: return "int16_t";
    case FieldType::u32: return "uint32_t";
    case FieldType::i32: return "int32_t";
    case FieldType::u64: return "uint64_t";
    case FieldType::i64: return "int64_t";
    case FieldType::f32: return "float";
    case FieldType::f64: return "double";
    case FieldType::ch: return "char";
  }
  return "";
}

const MessageDef* find_message(uint32_t id) {
  for (const MessageDef& def : messages())
    if (def.id == id) return &def;
  return nullptr;
}

const MessageDef& message(std::string_view name) {
  for (const MessageDef& def : messages())
    if (name == def.name) return def;
  throw std::out_of_range("no MAVLink message " + std::string(name) + " in the table");
}

uint16_t x25_crc(std::span<const uint8_t> bytes, uint16_t crc) {
  for (const uint8_t byte : bytes) {
    uint8_t tmp = byte ^ static_cast<uint8_t>(crc & 0xFF);
    tmp ^= static_cast<uint8_t>(tmp << 4);
    crc = static_cast<uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

namespace {

uint16_t crc_text(std::string_view text, uint16_t crc) {
  return x25_crc({reinterpret_cast<const uint8_t*>(text.data()), text.size()}, crc);
}

}  // namespace

std::vector<size_t> wire_order(const MessageDef& def) {
  std::vector<size_t> base, extensions;
  for (size_t i = 0; i < def.fields.size(); ++i) (def.fields[i].extension ? extensions : base).push_back(i);
  std::stable_sort(base.begin(), base.end(),
                   [&](size_t a, size_t b) { return type_size(def.fields[a].type) > type_size(def.fields[b].type); });
  base.insert(base.end(), extensions.begin(), extensions.end());
  return base;
}

uint8_t compute_crc_extra(const MessageDef& def) {
  uint16_t crc = crc_text(std::string(def.name) + " ", 0xFFFF);
  for (const size_t i : wire_order(def)) {
    const FieldDef& field = def.fields[i];
    if (field.extension) continue;
    crc = crc_text(std::string(type_name(field.type)) + " ", crc);
    crc = crc_text(std::string(field.name) + " ", crc);
    if (field.array_length > 1) crc = x25_crc(std::span<const uint8_t>(&field.array_length, 1), crc);
  }
  return static_cast<uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

size_t full_payload_size(const MessageDef& def) {
  size_t size = 0;
  for (const FieldDef& field : def.fields) size += type_size(field.type) * field.array_length;
  return size;
}

Message::Message(const MessageDef& def) : def_(&def) {
  size_t n = 0;
  for (const FieldDef& field : def.fields) {
    offset_.push_back(n);
    n += field.array_length;
  }
  values_.assign(n, 0.0);
}

size_t Message::field_index(std::string_view field) const {
  for (size_t i = 0; i < def_->fields.size(); ++i)
    if (field == def_->fields[i].name) return i;
  throw std::out_of_range(std::string(def_->name) + " has no field " + std::string(field));
}

size_t Message::slot(std::string_view field, size_t index) const {
  const size_t i = field_index(field);
  if (index >= def_->fields[i].array_length)
    throw std::out_of_range(std::string(def_->name) + "." + std::string(field) + ": index " + std::to_string(index) +
                            " beyond its length");
  return offset_[i] + index;
}

void Message::set(std::string_view field, double value, size_t index) { values_[slot(field, index)] = value; }
double Message::get(std::string_view field, size_t index) const { return values_[slot(field, index)]; }

void Message::set_text(std::string_view field, std::string_view text) {
  const size_t i = field_index(field);
  const size_t length = def_->fields[i].array_length;
  for (size_t k = 0; k < length; ++k) values_[offset_[i] + k] = k < text.size() ? static_cast<unsigned char>(text[k]) : 0;
}

std::string Message::text(std::string_view field) const {
  const size_t i = field_index(field);
  std::string out;
  for (size_t k = 0; k < def_->fields[i].array_length && values_[offset_[i] + k] != 0; ++k)
    out.push_back(static_cast<char>(static_cast<unsigned char>(values_[offset_[i] + k])));
  return out;
}

namespace {

// Little endian on the wire; the host order is checked at compile time.
static_assert(std::endian::native == std::endian::little, "the codec writes host-order bytes: a little-endian host");

template <class T>
void put(uint8_t* at, double value) {
  const T v = static_cast<T>(value);
  std::memcpy(at, &v, sizeof v);
}

template <class T>
double take(const uint8_t* at) {
  T v;
  std::memcpy(&v, at, sizeof v);
  return static_cast<double>(v);
}

// An integer field gets the value rounded toward zero and held in the type's range.
template <class T>
double integral(double value) {
  if (std::isnan(value)) return 0;
  return std::clamp(std::trunc(value), static_cast<double>(std::numeric_limits<T>::min()),
                    static_cast<double>(std::numeric_limits<T>::max()));
}

void write_element(uint8_t* at, FieldType type, double value) {
  switch (type) {
    case FieldType::u8: case FieldType::ch: put<uint8_t>(at, integral<uint8_t>(value)); break;
    case FieldType::i8: put<int8_t>(at, integral<int8_t>(value)); break;
    case FieldType::u16: put<uint16_t>(at, integral<uint16_t>(value)); break;
    case FieldType::i16: put<int16_t>(at, integral<int16_t>(value)); break;
    case FieldType::u32: put<uint32_t>(at, integral<uint32_t>(value)); break;
    case FieldType::i32: put<int32_t>(at, integral<int32_t>(value)); break;
    // 2^64 − 1 is not a double: the clamp's top is 2^64, which the cast would overflow.
    case FieldType::u64: put<uint64_t>(at, std::min(integral<uint64_t>(value), 18446744073709549568.0)); break;
    case FieldType::i64: put<int64_t>(at, std::min(integral<int64_t>(value), 9223372036854774784.0)); break;
    case FieldType::f32: put<float>(at, value); break;
    case FieldType::f64: put<double>(at, value); break;
  }
}

double read_element(const uint8_t* at, FieldType type) {
  switch (type) {
    case FieldType::u8: case FieldType::ch: return take<uint8_t>(at);
    case FieldType::i8: return take<int8_t>(at);
    case FieldType::u16: return take<uint16_t>(at);
    case FieldType::i16: return take<int16_t>(at);
    case FieldType::u32: return take<uint32_t>(at);
    case FieldType::i32: return take<int32_t>(at);
    case FieldType::u64: return take<uint64_t>(at);
    case FieldType::i64: return take<int64_t>(at);
    case FieldType::f32: return take<float>(at);
    case FieldType::f64: return take<double>(at);
  }
  return 0;
}

}  // namespace

std::vector<uint8_t> Message::encode_payload() const {
  std::vector<uint8_t> out(full_payload_size(*def_), 0);
  size_t at = 0;
  for (const size_t i : wire_order(*def_)) {
    const FieldDef& field = def_->fields[i];
    for (size_t k = 0; k < field.array_length; ++k, at += type_size(field.type))
      write_element(out.data() + at, field.type, values_[offset_[i] + k]);
  }
  size_t length = out.size();
  while (length > 1 && out[length - 1] == 0) --length;
  out.resize(length);
  return out;
}

Message Message::decode_payload(const MessageDef& def, std::span<const uint8_t> payload) {
  std::vector<uint8_t> full(full_payload_size(def), 0);
  if (payload.size() > full.size())
    throw std::invalid_argument(std::string(def.name) + ": payload of " + std::to_string(payload.size()) +
                                " bytes, longer than its " + std::to_string(full.size()));
  std::copy(payload.begin(), payload.end(), full.begin());
  Message message(def);
  size_t at = 0;
  for (const size_t i : wire_order(def)) {
    const FieldDef& field = def.fields[i];
    for (size_t k = 0; k < field.array_length; ++k, at += type_size(field.type))
      message.values_[message.offset_[i] + k] = read_element(full.data() + at, field.type);
  }
  return message;
}

std::vector<uint8_t> encode_frame(const Message& message, const FrameHeader& header) {
  const std::vector<uint8_t> payload = message.encode_payload();
  const uint32_t id = message.def().id;
  std::vector<uint8_t> frame(kHeaderBytes + payload.size() + 2, 0);
  frame[0] = kMagicV2;
  frame[1] = static_cast<uint8_t>(payload.size());
  // frame[2], frame[3]: no incompatibility or compatibility flags (unsigned).
  frame[4] = header.sequence;
  frame[5] = header.system_id;
  frame[6] = header.component_id;
  for (int k = 0; k < 3; ++k) frame[7 + k] = static_cast<uint8_t>((id >> (8 * k)) & 0xFF);
  std::copy(payload.begin(), payload.end(), frame.begin() + kHeaderBytes);
  const size_t end = kHeaderBytes + payload.size();
  uint16_t crc = x25_crc(std::span<const uint8_t>(frame).subspan(1, end - 1));
  crc = x25_crc(std::span<const uint8_t>(&message.def().crc_extra, 1), crc);
  frame[end] = static_cast<uint8_t>(crc & 0xFF);
  frame[end + 1] = static_cast<uint8_t>(crc >> 8);
  return frame;
}

void FrameParser::feed(std::span<const uint8_t> bytes) {
  if (start_ > 0 && start_ * 2 > buffer_.size()) {  // drop what was consumed, now and then
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

std::optional<Received> FrameParser::next() {
  const uint8_t* data = buffer_.data() + start_;
  const size_t available = buffer_.size() - start_;
  if (available == 0) return std::nullopt;
  if (data[0] != kMagicV2) {
    const size_t skipped = std::find(data, data + available, kMagicV2) - data;
    start_ += skipped;
    Received r{Received::Kind::garbage, {}, 0, skipped, false, std::nullopt};
    return r;
  }
  if (available < kHeaderBytes) return std::nullopt;
  const size_t length = data[1];
  const bool is_signed = (data[2] & kIncompatSigned) != 0;
  const size_t total = kHeaderBytes + length + 2 + (is_signed ? kSignatureBytes : 0);
  if (available < total) return std::nullopt;
  Received r{Received::Kind::message, {data[4], data[5], data[6]},
             static_cast<uint32_t>(data[7]) | (static_cast<uint32_t>(data[8]) << 8) | (static_cast<uint32_t>(data[9]) << 16),
             0, is_signed, std::nullopt};
  const MessageDef* def = find_message(r.message_id);
  if (def == nullptr) {
    r.kind = Received::Kind::unknown;
    start_ += total;
    return r;
  }
  uint16_t crc = x25_crc({data + 1, kHeaderBytes - 1 + length});
  crc = x25_crc(std::span<const uint8_t>(&def->crc_extra, 1), crc);
  const uint16_t sent = static_cast<uint16_t>(data[kHeaderBytes + length] | (data[kHeaderBytes + length + 1] << 8));
  if (crc != sent) {
    // Resynchronise on the next 0xFD: this one may not have started a frame.
    r.kind = Received::Kind::bad_crc;
    start_ += 1;
    return r;
  }
  if (length > full_payload_size(*def)) {
    r.kind = Received::Kind::bad_length;
    start_ += total;
    return r;
  }
  r.message = Message::decode_payload(*def, {data + kHeaderBytes, length});
  start_ += total;
  return r;
}

std::string_view kind_name(Received::Kind kind) {
  switch (kind) {
    case Received::Kind::message: return "message";
    case Received::Kind::unknown: return "unknown message id";
    case Received::Kind::bad_crc: return "bad CRC";
    case Received::Kind::bad_length: return "payload longer than the message";
    case Received::Kind::garbage: return "bytes that do not start a MAVLink 2 frame";
  }
  return "";
}

}  // namespace recoil::px4::mavlink
