// JSON as recoil writes it, by hand and in field order: the replay page's
// data block (replay.cpp) and the recording's messages (recording.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace recoil {

// A JSON string literal of `text`: '"' and '\' escaped, \n \r \t as such,
// other control characters as \u00XX, and '<' as \u003c, so that no
// "</script" in a string can close the block a page holds it in.
void append_json_string(std::string& out, std::string_view text);
// A JSON number: the shortest text that reads back as the same double; null
// for NaN and ±inf, which JSON has not.
void append_json_number(std::string& out, double v);

// A small builder: fields in order, the values as above; `key` nullptr for an
// array's items. The vector, quaternion, colour and time shapes are those of
// Foxglove's well-known schemas.
class JsonWriter {
 public:
  JsonWriter& open(const char* key = nullptr) { return begin(key, '{'); }
  JsonWriter& open_array(const char* key = nullptr) { return begin(key, '['); }
  JsonWriter& close();
  JsonWriter& number(const char* key, double v);
  JsonWriter& integer(const char* key, long long v);
  JsonWriter& boolean(const char* key, bool v);
  JsonWriter& string(const char* key, std::string_view v);
  JsonWriter& vec3(const char* key, double x, double y, double z) {
    return open(key).number("x", x).number("y", y).number("z", z).close();
  }
  JsonWriter& quat(const char* key, double w, double x, double y, double z) {
    return open(key).number("x", x).number("y", y).number("z", z).number("w", w).close();
  }
  JsonWriter& color(double r, double g, double b, double a) {
    return open("color").number("r", r).number("g", g).number("b", b).number("a", a).close();
  }
  JsonWriter& time(const char* key, uint64_t ns) {
    return open(key).integer("sec", ns / 1000000000).integer("nsec", ns % 1000000000).close();
  }
  // The text so far (the writer starts again empty).
  std::string take();

 private:
  JsonWriter& begin(const char* key, char bracket);
  void name(const char* key);
  void trim();  // the comma after the last value
  std::string text_;
  std::string closers_;
};

}  // namespace recoil
