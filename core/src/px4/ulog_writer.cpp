#include "recoil/px4/ulog_writer.hpp"

#include <cstring>
#include <stdexcept>

namespace recoil::px4 {

namespace {

template <class T>
void put(std::string& s, T v) {  // little-endian, as every machine this builds on
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  s.append(bytes, sizeof(T));
}

std::string key_value(std::string_view key, std::string_view value) {
  if (key.size() > 255) throw std::invalid_argument("ULog: a key is at most 255 bytes: " + std::string(key));
  std::string payload;
  put<uint8_t>(payload, static_cast<uint8_t>(key.size()));
  payload += key;
  payload += value;
  return payload;
}

}  // namespace

UlogWriter::UlogWriter(std::ostream& out, uint64_t start_timestamp_us) : out_(out) {
  std::string header(reinterpret_cast<const char*>(kUlogMagic), sizeof kUlogMagic);
  put<uint8_t>(header, 1);  // version
  put<uint64_t>(header, start_timestamp_us);
  out_.write(header.data(), static_cast<std::streamsize>(header.size()));
  bytes_ += header.size();
  std::string flags(8 + 8 + 3 * 8, '\0');  // compat, incompat, appended offsets: none
  message(UlogType::flag_bits, flags);
}

void UlogWriter::definitions_only(const char* what) const {
  if (data_section_) throw std::logic_error(std::string("ULog: ") + what + " after the first subscription");
}

void UlogWriter::info(std::string_view name, std::string_view text) {
  definitions_only("an information message");
  message(UlogType::info, key_value("char[" + std::to_string(text.size()) + "] " + std::string(name), text));
}

void UlogWriter::info(std::string_view name, int32_t value) {
  definitions_only("an information message");
  std::string v;
  put<int32_t>(v, value);
  message(UlogType::info, key_value("int32_t " + std::string(name), v));
}

void UlogWriter::parameter(std::string_view name, float value) {
  definitions_only("a parameter");
  std::string v;
  put<float>(v, value);
  message(UlogType::parameter, key_value("float " + std::string(name), v));
}

void UlogWriter::format(std::string_view definition) {
  definitions_only("a format");
  message(UlogType::format, definition);
}

uint16_t UlogWriter::subscribe(std::string_view format_name, uint8_t multi_id) {
  data_section_ = true;
  std::string payload;
  put<uint8_t>(payload, multi_id);
  put<uint16_t>(payload, next_msg_id_);
  payload += format_name;
  message(UlogType::add_logged, payload);
  return next_msg_id_++;
}

void UlogWriter::data(uint16_t msg_id, const void* bytes, size_t size) {
  std::string payload;
  put<uint16_t>(payload, msg_id);
  payload.append(static_cast<const char*>(bytes), size);
  message(UlogType::data, payload);
}

void UlogWriter::log(uint8_t level, uint64_t timestamp_us, std::string_view text) {
  data_section_ = true;
  std::string payload;
  put<uint8_t>(payload, level);
  put<uint64_t>(payload, timestamp_us);
  payload += text;
  message(UlogType::logging, payload);
}

void UlogWriter::sync() {
  data_section_ = true;
  message(UlogType::sync, std::string_view(reinterpret_cast<const char*>(kUlogSyncMagic), sizeof kUlogSyncMagic));
}

void UlogWriter::message(UlogType type, std::string_view payload) {
  if (payload.size() > 0xFFFF) throw std::invalid_argument("ULog: a message payload is at most 65535 bytes");
  std::string head;
  put<uint16_t>(head, static_cast<uint16_t>(payload.size()));
  put<uint8_t>(head, static_cast<uint8_t>(type));
  out_.write(head.data(), 3);
  out_.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  bytes_ += 3 + payload.size();
}

}  // namespace recoil::px4
