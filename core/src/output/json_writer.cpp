#include "recoil/core/json_writer.hpp"

#include <cmath>
#include <cstdio>

#include "recoil/core/number_text.hpp"
#include "recoil/core/output_file.hpp"

namespace recoil {

void append_json_string(std::string& out, std::string_view text) {
  out += '"';
  for (unsigned char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '<': out += "\\u003c"; break;
      default:
        if (c < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
          out += buffer;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += '"';
}

void append_json_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  append_number(out, v);
}

JsonWriter& JsonWriter::close() {
  trim();
  text_ += closers_.back();
  closers_.pop_back();
  text_ += ',';
  return *this;
}

JsonWriter& JsonWriter::number(const char* key, double v) {
  name(key);
  append_json_number(text_, v);
  text_ += ',';
  return *this;
}

JsonWriter& JsonWriter::integer(const char* key, long long v) {
  name(key);
  text_ += std::to_string(v) + ',';
  return *this;
}

JsonWriter& JsonWriter::boolean(const char* key, bool v) {
  name(key);
  text_ += v ? "true," : "false,";
  return *this;
}

JsonWriter& JsonWriter::string(const char* key, std::string_view v) {
  name(key);
  append_json_string(text_, v);
  text_ += ',';
  return *this;
}

std::string JsonWriter::take() {
  trim();
  std::string out = std::move(text_);
  text_.clear();
  return out;
}

JsonWriter& JsonWriter::begin(const char* key, char bracket) {
  name(key);
  text_ += bracket;
  closers_.push_back(bracket == '{' ? '}' : ']');
  return *this;
}

void JsonWriter::name(const char* key) {
  if (!key) return;
  text_ += '"';
  text_ += key;
  text_ += "\":";
}

void JsonWriter::trim() {
  if (!text_.empty() && text_.back() == ',') text_.pop_back();
}

}  // namespace recoil
