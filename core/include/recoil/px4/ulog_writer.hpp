// A writer of PX4's ULog format (version 1, the `.ulg` files of PX4's logger),
// as its specification gives it (docs.px4.io, "ULog File Format"):
//   header: "ULog" 01 12 35, version byte 1, uint64 start timestamp (µs);
//   then messages, each a uint16 msg_size (of the payload), a uint8 type and
//   the payload: 'B' flag bits first, 'I' information, 'P' parameters and
//   'F' formats (the definitions section), then 'A' subscriptions, 'D' data,
//   'L' logged strings and 'S' sync markers (the data section).
// Little-endian throughout; every format starts with `uint64_t timestamp` (µs).
// Definitions must all come before the first subscription: the writer throws
// std::logic_error if one comes later.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>

namespace recoil::px4 {

// The ULog message types this project writes and reads.
enum class UlogType : uint8_t {
  flag_bits = 'B', format = 'F', info = 'I', info_multiple = 'M', parameter = 'P', parameter_default = 'Q',
  add_logged = 'A', remove_logged = 'R', data = 'D', logging = 'L', logging_tagged = 'C', sync = 'S',
  dropout = 'O',
};

inline constexpr uint8_t kUlogMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
inline constexpr uint8_t kUlogSyncMagic[8] = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
// incompat_flags[0] bit 0: the file has appended data at appended_offsets[].
inline constexpr uint8_t kUlogIncompatDataAppended = 1;
// PX4's log levels ('L' messages): '0' emergency ... '7' debug.
inline constexpr uint8_t kUlogLevelInfo = '6', kUlogLevelWarning = '4';

class UlogWriter {
 public:
  // Writes the header and the flag bits (no flags set).
  UlogWriter(std::ostream& out, uint64_t start_timestamp_us);
  UlogWriter(const UlogWriter&) = delete;
  UlogWriter& operator=(const UlogWriter&) = delete;

  // 'I' with key "char[len] name".
  void info(std::string_view name, std::string_view text);
  // 'I' with key "int32_t name" / 'P' "float name".
  void info(std::string_view name, int32_t value);
  void parameter(std::string_view name, float value);
  // 'F': "name:type field;type field;...", the fields in the order of the payload.
  void format(std::string_view definition);
  // 'A': a subscription to a format by name; returns its msg_id (0, 1, ...).
  uint16_t subscribe(std::string_view format_name, uint8_t multi_id = 0);
  // 'D': one message; `bytes` as the format lays them out (trailing padding may be left off).
  void data(uint16_t msg_id, const void* bytes, size_t size);
  template <class Message>
  void record(uint16_t msg_id, const Message& m, size_t logged_size = sizeof(Message)) {
    data(msg_id, static_cast<const void*>(&m), logged_size);
  }
  // 'L': a logged string at a time.
  void log(uint8_t level, uint64_t timestamp_us, std::string_view text);
  // 'S': a marker a reader can resynchronise on after a corrupt stretch.
  void sync();

  uint64_t bytes_written() const { return bytes_; }

 private:
  void message(UlogType type, std::string_view payload);
  void definitions_only(const char* what) const;

  std::ostream& out_;
  uint64_t bytes_ = 0;
  uint16_t next_msg_id_ = 0;
  bool data_section_ = false;
};

}  // namespace recoil::px4
