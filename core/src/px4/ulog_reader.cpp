#include "recoil/px4/ulog_reader.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <functional>
#include <sys/stat.h>

#include "recoil/px4/ulog_writer.hpp"

namespace recoil::px4 {

namespace {

constexpr int kMaxNesting = 8;
constexpr uint32_t kMaxFormatBytes = 0xFFFF;

uint32_t basic_size(const std::string& type) {
  if (type == "int8_t" || type == "uint8_t" || type == "bool" || type == "char") return 1;
  if (type == "int16_t" || type == "uint16_t") return 2;
  if (type == "int32_t" || type == "uint32_t" || type == "float") return 4;
  if (type == "int64_t" || type == "uint64_t" || type == "double") return 8;
  return 0;
}

template <class T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

double basic_value(const std::string& type, const uint8_t* p) {
  if (type == "float") return load<float>(p);
  if (type == "double") return load<double>(p);
  if (type == "uint8_t" || type == "bool" || type == "char") return load<uint8_t>(p);
  if (type == "int8_t") return load<int8_t>(p);
  if (type == "uint16_t") return load<uint16_t>(p);
  if (type == "int16_t") return load<int16_t>(p);
  if (type == "uint32_t") return load<uint32_t>(p);
  if (type == "int32_t") return load<int32_t>(p);
  if (type == "uint64_t") return static_cast<double>(load<uint64_t>(p));
  return static_cast<double>(load<int64_t>(p));  // int64_t
}

// "float[3]" → ("float", 3); "float" → ("float", 0).
std::pair<std::string, uint32_t> split_array(const std::string& type, const std::function<void(const std::string&)>& fail) {
  const size_t open = type.find('[');
  if (open == std::string::npos) return {type, 0};
  if (type.back() != ']' || open + 2 > type.size() - 1) fail("a malformed array type '" + type + "'");
  const std::string digits = type.substr(open + 1, type.size() - open - 2);
  if (digits.empty() || digits.size() > 5 || !std::all_of(digits.begin(), digits.end(), ::isdigit))
    fail("a malformed array length in '" + type + "'");
  const uint32_t n = static_cast<uint32_t>(std::stoul(digits));
  if (n > kMaxFormatBytes) fail("an array length out of range in '" + type + "'");
  return {type.substr(0, open), n};
}

class Parser {
 public:
  Parser(const std::string& bytes, const std::string& name) : b_(reinterpret_cast<const uint8_t*>(bytes.data())), n_(bytes.size()) {
    out_.path = name;
  }

  UlogFile parse() {
    if (n_ < 16) fail_at(0, "not a ULog file: " + std::to_string(n_) + " bytes, shorter than the 16-byte header");
    if (std::memcmp(b_, kUlogMagic, sizeof kUlogMagic) != 0) fail_at(0, "not a ULog file (no \"ULog\" magic)");
    out_.version = b_[7];
    out_.start_timestamp_us = load<uint64_t>(b_ + 8);
    size_t pos = 16;
    uint64_t data_end = n_, appended = 0;
    bool first = true, data_section = false;
    while (pos < data_end) {
      if (data_end - pos < 3) fail_at(pos, "truncated: " + std::to_string(data_end - pos) + " bytes left, less than a message header");
      const uint16_t size = load<uint16_t>(b_ + pos);
      const uint8_t type = b_[pos + 2];
      const size_t start = pos + 3;
      at_ = pos;
      if (!data_section && is_data_type(type)) {
        data_section = true;
        resolve_formats();
      }
      if (start + size > data_end)
        fail_at(pos, "truncated: a '" + type_name(type) + "' message of " + std::to_string(size) +
                         " bytes runs past the end of the file (" + std::to_string(n_) + " bytes)");
      const uint8_t* p = b_ + start;
      switch (static_cast<UlogType>(type)) {
        case UlogType::flag_bits:
          if (!first) fail("flag bits ('B') after the first message");
          if (size < 40) fail("a flag-bits message of " + std::to_string(size) + " bytes, less than 40");
          for (int i = 0; i < 8; ++i)
            if (p[8 + i] & (i == 0 ? ~kUlogIncompatDataAppended : 0xFF))
              fail("an incompatible flag this reader does not know (incompat_flags[" + std::to_string(i) + "] = " +
                   std::to_string(p[8 + i]) + ")");
          if (p[8] & kUlogIncompatDataAppended) {
            appended = load<uint64_t>(p + 16);
            if (appended != 0) {
              if (appended < start + size || appended > n_) fail("an appended-data offset " + std::to_string(appended) + " outside the file");
              out_.has_appended_data = true;
            }
          }
          break;
        case UlogType::format: {
          if (data_section) fail("a format ('F') in the data section");
          const std::string def(reinterpret_cast<const char*>(p), size);
          const size_t colon = def.find(':');
          if (colon == std::string::npos || colon == 0) fail("a format without 'name:'");
          UlogFormat f;
          f.name = def.substr(0, colon);
          f.definition = def;
          out_.formats[f.name] = std::move(f);
          break;
        }
        case UlogType::info: case UlogType::parameter: key_value(p, size, 0, static_cast<UlogType>(type)); break;
        case UlogType::info_multiple: key_value(p, size, 1, UlogType::info_multiple); break;
        case UlogType::parameter_default: key_value(p, size, 1, UlogType::parameter_default); break;
        case UlogType::add_logged: {
          if (size < 4) fail("a subscription ('A') of " + std::to_string(size) + " bytes");
          const uint8_t multi = p[0];
          const uint16_t id = load<uint16_t>(p + 1);
          const std::string name(reinterpret_cast<const char*>(p + 3), size - 3);
          auto f = out_.formats.find(name);
          if (f == out_.formats.end()) fail("a subscription to '" + name + "', a format the file does not define");
          if (topic_index_.count(id)) {
            if (out_.topics[topic_index_[id]].name != name) fail("msg_id " + std::to_string(id) + " subscribed twice");
            break;
          }
          topic_index_[id] = out_.topics.size();
          out_.topics.push_back({id, multi, name, &f->second, {}});
          break;
        }
        case UlogType::remove_logged: break;
        case UlogType::data: {
          if (size < 2) fail("a data message ('D') of " + std::to_string(size) + " bytes");
          const uint16_t id = load<uint16_t>(p);
          auto t = topic_index_.find(id);
          if (t == topic_index_.end()) fail("a data message for msg_id " + std::to_string(id) + ", never subscribed");
          UlogTopic& topic = out_.topics[t->second];
          const uint32_t stride = topic.format->size;
          if (size - 2u < stride)
            fail("a '" + topic.name + "' message of " + std::to_string(size - 2) + " bytes, its format needs " + std::to_string(stride));
          topic.records.insert(topic.records.end(), p + 2, p + 2 + stride);
          break;
        }
        case UlogType::logging: case UlogType::logging_tagged: {
          const size_t head = type == 'L' ? 9 : 11;
          if (size < head) fail("a logged string of " + std::to_string(size) + " bytes");
          UlogLogLine line;
          line.level = p[0];
          line.timestamp_us = load<uint64_t>(p + head - 8);
          line.text.assign(reinterpret_cast<const char*>(p + head), size - head);
          out_.log_lines.push_back(std::move(line));
          break;
        }
        case UlogType::sync:
          if (size < 8 || std::memcmp(p, kUlogSyncMagic, 8) != 0) fail("a sync message ('S') without its magic");
          ++out_.sync_count;
          break;
        case UlogType::dropout:
          if (size < 2) fail("a dropout message ('O') of " + std::to_string(size) + " bytes");
          ++out_.dropout_count;
          out_.dropout_ms += load<uint16_t>(p);
          break;
        default:
          fail("corrupt: an unknown message type " + type_name(type));
      }
      first = false;
      pos = start + size;
      if (appended && pos == appended) data_end = n_;  // the appended stretch follows on directly
    }
    if (!data_section) resolve_formats();
    return std::move(out_);
  }

 private:
  static bool is_data_type(uint8_t t) { return std::strchr("ARDLCSO", t) != nullptr && t != 0; }
  static std::string type_name(uint8_t t) {
    if (t >= 0x20 && t < 0x7F) return std::string(1, static_cast<char>(t));
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", t);
    return hex;
  }
  [[noreturn]] void fail_at(size_t at, const std::string& what) const {
    throw UlogError(out_.path + ": " + what + ", at byte " + std::to_string(at));
  }
  [[noreturn]] void fail(const std::string& what) const { fail_at(at_, what); }

  void key_value(const uint8_t* p, uint16_t size, size_t skip, UlogType type) {
    if (size < skip + 1 || p[skip] + skip + 1 > size) fail("a key longer than its message");
    const std::string key(reinterpret_cast<const char*>(p + skip + 1), p[skip]);
    const uint8_t* value = p + skip + 1 + p[skip];
    const size_t value_size = size - skip - 1 - p[skip];
    const size_t space = key.find(' ');
    if (space == std::string::npos) fail("a key without a type: '" + key + "'");
    const std::string name = key.substr(space + 1);
    const auto [base, length] = split_array(key.substr(0, space), [this](const std::string& w) { fail(w); });
    if (type == UlogType::parameter_default) return;  // the defaults are not needed here
    if (base == "char") {
      std::string text(reinterpret_cast<const char*>(value), value_size);
      if (type == UlogType::info_multiple) out_.info[name] += text;
      else out_.info[name] = text;
      return;
    }
    const uint32_t bytes = basic_size(base);
    if (bytes == 0 || value_size < bytes) return;  // a type of no use here; kept out rather than refused
    const double v = basic_value(base, value);
    if (type == UlogType::parameter) out_.parameters[name] = v;
    else out_.info[name] = std::to_string(v);
  }

  // Sizes and flattened fields of every format, nested ones included.
  void resolve_formats() {
    for (auto& [name, f] : out_.formats) {
      std::vector<UlogField> fields;
      uint32_t trailing_padding = 0;
      f.size = flatten(f, "", 0, fields, 0, trailing_padding);
      f.size -= trailing_padding;  // PX4 leaves a format's trailing padding out of every message
      f.fields = std::move(fields);
    }
  }

  uint32_t flatten(const UlogFormat& f, const std::string& prefix, uint32_t offset, std::vector<UlogField>& fields,
                   int depth, uint32_t& trailing_padding) {
    if (depth > kMaxNesting) fail("format '" + f.name + "' nests more than " + std::to_string(kMaxNesting) + " deep");
    const std::string body = f.definition.substr(f.definition.find(':') + 1);
    uint32_t size = 0;
    size_t start = 0;
    while (start < body.size()) {
      size_t end = body.find(';', start);
      if (end == std::string::npos) end = body.size();
      const std::string item = body.substr(start, end - start);
      start = end + 1;
      if (item.empty()) continue;
      const size_t space = item.find(' ');
      if (space == std::string::npos) fail("format '" + f.name + "': a field without a name: '" + item + "'");
      const std::string field_name = item.substr(space + 1);
      const auto [base, length] = split_array(item.substr(0, space), [this](const std::string& w) { fail(w); });
      const uint32_t count = base == item.substr(0, space) ? 1 : length;
      const bool padding = field_name.rfind("_padding", 0) == 0;
      uint32_t element = basic_size(base);
      const bool basic = element != 0;
      for (uint32_t i = 0; i < count; ++i) {
        const std::string full = prefix + field_name + (length ? "[" + std::to_string(i) + "]" : "");
        if (basic) {
          if (!padding) fields.push_back({full, base, offset + size});
        } else {
          auto nested = out_.formats.find(base);
          if (nested == out_.formats.end()) fail("format '" + f.name + "': an unknown type '" + base + "'");
          uint32_t unused = 0;
          element = flatten(nested->second, full + ".", offset + size, fields, depth + 1, unused);
        }
        size += element;
        if (size > kMaxFormatBytes) fail("format '" + f.name + "' is larger than a message can carry");
      }
      trailing_padding = padding ? trailing_padding + element * count : 0;
    }
    return size;
  }

  const uint8_t* b_;
  size_t n_;
  size_t at_ = 0;
  UlogFile out_;
  std::map<uint16_t, size_t> topic_index_;
};

}  // namespace

const UlogField* UlogFormat::field(const std::string& name) const {
  for (const UlogField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::vector<double> UlogTopic::column(const std::string& name_of_field) const {
  const UlogField* f = format->field(name_of_field);
  if (!f) throw UlogError("topic '" + name + "' has no field '" + name_of_field + "'");
  std::vector<double> out(count());
  for (size_t i = 0; i < out.size(); ++i) out[i] = basic_value(f->type, records.data() + i * format->size + f->offset);
  return out;
}

std::vector<uint64_t> UlogTopic::timestamps_us() const {
  const UlogField* f = format->field("timestamp");
  if (!f || f->type != "uint64_t") throw UlogError("topic '" + name + "' has no uint64_t timestamp");
  std::vector<uint64_t> out(count());
  for (size_t i = 0; i < out.size(); ++i) out[i] = load<uint64_t>(records.data() + i * format->size + f->offset);
  return out;
}

const UlogTopic* UlogFile::topic(const std::string& name, uint8_t multi_id) const {
  for (const UlogTopic& t : topics)
    if (t.name == name && t.multi_id == multi_id) return &t;
  return nullptr;
}

const UlogTopic& UlogFile::require(const std::string& name, const std::string& needed_for) const {
  const UlogTopic* t = topic(name);
  if (!t || t->count() == 0)
    throw UlogError(path + ": no " + (t ? "messages of '" : "topic '") + name + "' (needed for " + needed_for + ")");
  return *t;
}

UlogFile parse_ulog(const std::string& bytes, const std::string& name) { return Parser(bytes, name).parse(); }

UlogFile read_ulog(const std::string& path, uint64_t max_file_bytes) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw UlogError(path + ": cannot open: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw UlogError(path + ": not a regular file");
  if (static_cast<uint64_t>(st.st_size) > max_file_bytes)
    throw UlogError(path + ": " + std::to_string(st.st_size) + " bytes, over the " + std::to_string(max_file_bytes) +
                    " a ULog file may have here");
  std::ifstream in(path, std::ios::binary);
  std::string bytes(static_cast<size_t>(st.st_size), '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())))
    throw UlogError(path + ": cannot read: " + std::strerror(errno));
  return parse_ulog(bytes, path);
}

}  // namespace recoil::px4
