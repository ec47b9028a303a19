// The one JSON writer of the replay page and the recording
// (recoil/core/json_writer.hpp), against texts written out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "recoil/core/json_writer.hpp"

namespace {

std::string json_string(const std::string& text) {
  std::string out;
  recoil::append_json_string(out, text);
  return out;
}

TEST(JsonWriter, StringsEscapeQuotesBackslashesControlsAndTheOpeningOfATag) {
  EXPECT_EQ(json_string("plain"), "\"plain\"");
  EXPECT_EQ(json_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(json_string("l1\nl2\r\t"), "\"l1\\nl2\\r\\t\"");
  EXPECT_EQ(json_string(std::string("\x01\x1f", 2)), "\"\\u0001\\u001f\"");
  EXPECT_EQ(json_string("</script>"), "\"\\u003c/script>\"");  // cannot close the page's data block
  EXPECT_EQ(json_string("‖p‖"), "\"‖p‖\"");                     // UTF-8 passes as it is
}

TEST(JsonWriter, NumbersAreShortestRoundTripAndNonFiniteOnesNull) {
  std::string out;
  recoil::append_json_number(out, 0.1);
  out += ',';
  recoil::append_json_number(out, -2.5e-7);
  out += ',';
  recoil::append_json_number(out, NAN);
  out += ',';
  recoil::append_json_number(out, INFINITY);
  EXPECT_EQ(out, "0.1,-2.5e-07,null,null");
}

TEST(JsonWriter, BuildsObjectsAndArraysInFieldOrderWithoutTrailingCommas) {
  recoil::JsonWriter j;
  j.open().string("name", "IT-Policy").integer("n", -3).boolean("lost", false).open_array("xs");
  j.number(nullptr, 1).number(nullptr, 2.5).close().vec3("v", 1, 0, -1).time("t", 2500000001ull).close();
  EXPECT_EQ(j.take(),
            "{\"name\":\"IT-Policy\",\"n\":-3,\"lost\":false,\"xs\":[1,2.5],\"v\":{\"x\":1,\"y\":0,\"z\":-1},"
            "\"t\":{\"sec\":2,\"nsec\":500000001}}");
  EXPECT_EQ(j.open().quat("q", 1, 0, 0, 0).close().take(), "{\"q\":{\"x\":0,\"y\":0,\"z\":0,\"w\":1}}");  // empty again after take
}

}  // namespace
