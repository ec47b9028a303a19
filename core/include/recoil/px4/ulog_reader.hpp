// A reader of PX4's ULog files (.ulg), real flight logs and recoil's own
// (ulog_writer.hpp gives the layout). It reads the whole file once and keeps
// every subscription's messages as fixed-size records, the formats' trailing
// padding restored, so a field is a column of numbers by its name:
//   const UlogFile log = read_ulog("flight.ulg");
//   const UlogTopic* gyro = log.topic("sensor_combined");
//   std::vector<double> x = gyro->column("gyro_rad[0]");
// What it handles: the flag bits (appended data read from its offsets on; an
// unknown incompatible flag refused), information and parameter messages,
// nested formats (a field of a nested type is "outer.inner", an array element
// "name[i]"), multi-instance topics (one UlogTopic per msg_id), removed
// subscriptions, 'S' sync markers, 'O' dropouts and 'L'/'C' logged strings.
// Anything else is an error: read_ulog throws UlogError, "FILE: what, at byte N".
// Bounds: a file of at most `max_file_bytes`; a format of at most 65535 bytes
// (what a message can carry) and nesting at most 8 deep, so a corrupt size or a
// format naming itself cannot ask for more memory than the file's size.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace recoil::px4 {

struct UlogError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One basic-typed value of a format, flattened: "accelerometer_m_s2[1]", "esc[2].esc_rpm".
struct UlogField {
  std::string name;
  std::string type;   // int8_t ... uint64_t, float, double, bool, char
  uint32_t offset = 0;  // in the record
};

struct UlogFormat {
  std::string name;
  std::string definition;       // as in the file: "name:type field;..."
  uint32_t size = 0;            // bytes of a record, padding included
  std::vector<UlogField> fields;  // basic-typed values, padding left out
  const UlogField* field(const std::string& name) const;  // nullptr if none
};

struct UlogTopic {
  uint16_t msg_id = 0;
  uint8_t multi_id = 0;
  std::string name;
  const UlogFormat* format = nullptr;
  std::vector<uint8_t> records;  // count() records of format->size bytes
  size_t count() const { return format && format->size ? records.size() / format->size : 0; }
  // Every record's value of a field, as double; throws UlogError naming the topic if it has no such field.
  std::vector<double> column(const std::string& field) const;
  std::vector<uint64_t> timestamps_us() const;  // the "timestamp" field
  bool has(const std::string& field) const { return format && format->field(field); }
};

struct UlogLogLine {
  uint8_t level = 0;  // '0' ... '7'
  uint64_t timestamp_us = 0;
  std::string text;
};

struct UlogFile {
  std::string path;
  uint8_t version = 0;
  uint64_t start_timestamp_us = 0;
  bool has_appended_data = false;
  std::map<std::string, std::string> info;  // 'I' messages (strings as text, numbers printed)
  std::map<std::string, double> parameters;   // 'P' (the last value of each)
  std::map<std::string, UlogFormat> formats;
  std::vector<UlogTopic> topics;  // by msg_id order of subscription
  std::vector<UlogLogLine> log_lines;
  uint64_t sync_count = 0, dropout_count = 0, dropout_ms = 0;

  // The first topic of that name with the given multi_id; nullptr if none.
  const UlogTopic* topic(const std::string& name, uint8_t multi_id = 0) const;
  // The same, throwing UlogError "FILE: no topic 'name' (needed for what)" when it is missing or empty.
  const UlogTopic& require(const std::string& name, const std::string& needed_for) const;
};

inline constexpr uint64_t kMaxUlogFileBytes = uint64_t{1} << 30;  // 1 GiB: hours of a full PX4 log

UlogFile read_ulog(const std::string& path, uint64_t max_file_bytes = kMaxUlogFileBytes);
// The same from bytes in memory (`name` names them in errors).
UlogFile parse_ulog(const std::string& bytes, const std::string& name);

}  // namespace recoil::px4
