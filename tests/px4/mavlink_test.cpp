// MAVLink 2: the message table against its XML, CRC_EXTRA against the values
// MAVLink publishes, the X.25 check value, field order, truncation, signing.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "recoil/px4/mavlink.hpp"

namespace mav = recoil::px4::mavlink;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(MavlinkCrc, X25MatchesTheCrc16Mcrf4xxCheckValue) {
  const std::string text = "123456789";
  EXPECT_EQ(mav::x25_crc({reinterpret_cast<const uint8_t*>(text.data()), text.size()}), 0x6F91);
}

TEST(MavlinkCrc, CrcExtraComputedFromTheDefinitionsEqualsMavlinksPublishedValues) {
  // The values of MAVLink's generated C headers (MAVLINK_MESSAGE_CRCS).
  const std::map<std::string, int> published = {{"HEARTBEAT", 50},           {"SET_ATTITUDE_TARGET", 49},
                                                {"HIL_ACTUATOR_CONTROLS", 47}, {"HIL_SENSOR", 108},
                                                {"HIL_GPS", 124},             {"HIL_STATE_QUATERNION", 4},
                                                {"NAMED_VALUE_FLOAT", 170}};
  ASSERT_EQ(mav::messages().size(), published.size());
  for (const auto& def : mav::messages()) {
    EXPECT_EQ(mav::compute_crc_extra(def), published.at(def.name)) << def.name;
    EXPECT_EQ(def.crc_extra, published.at(def.name)) << def.name;
  }
}

TEST(MavlinkTable, EveryMessageFieldTypeAndLengthAgreesWithTheXmlCopy) {
  const std::string xml = read_text(RECOIL_SOURCE_DIR "/core/src/px4/mavlink_messages.xml");
  ASSERT_FALSE(xml.empty());
  ASSERT_NE(xml.find("MIT licence"), std::string::npos);
  const std::regex message_re(R"re(<message id="(\d+)" name="(\w+)">([\s\S]*?)</message>)re");
  const std::regex token_re(R"re(<extensions/>|<field type="([^"]+)" name="(\w+)")re");
  size_t count = 0;
  for (std::sregex_iterator m(xml.begin(), xml.end(), message_re), end; m != end; ++m, ++count) {
    const mav::MessageDef* def = mav::find_message(std::stoul((*m)[1]));
    ASSERT_NE(def, nullptr) << (*m)[2];
    EXPECT_EQ(def->name, (*m)[2].str());
    const std::string body = (*m)[3];
    bool extension = false;
    size_t i = 0;
    for (std::sregex_iterator t(body.begin(), body.end(), token_re); t != end; ++t) {
      if ((*t)[0] == "<extensions/>") {
        extension = true;
        continue;
      }
      ASSERT_LT(i, def->fields.size()) << def->name;
      const mav::FieldDef& field = def->fields[i++];
      std::string type = (*t)[1];
      int length = 1;
      if (const auto bracket = type.find('['); bracket != std::string::npos) {
        length = std::stoi(type.substr(bracket + 1));
        type = type.substr(0, bracket);
      }
      if (type == "uint8_t_mavlink_version") type = "uint8_t";
      EXPECT_EQ(field.name, (*t)[2].str()) << def->name;
      EXPECT_EQ(mav::type_name(field.type), type) << def->name << "." << field.name;
      EXPECT_EQ(field.array_length, length) << def->name << "." << field.name;
      EXPECT_EQ(field.extension, extension) << def->name << "." << field.name;
    }
    EXPECT_EQ(i, def->fields.size()) << def->name;
  }
  EXPECT_EQ(count, mav::messages().size());
}

TEST(MavlinkPayload, FieldsGoLargestFirstAndExtensionsLastAsInTheSpec) {
  // HIL_SENSOR: time_usec (8), 13 floats and fields_updated (4 each, in order), then the id extension.
  const auto& def = mav::message("HIL_SENSOR");
  const auto order = mav::wire_order(def);
  std::vector<std::string> names;
  for (size_t i : order) names.push_back(def.fields[i].name);
  EXPECT_EQ(names.front(), "time_usec");
  EXPECT_EQ(names[1], "xacc");
  EXPECT_EQ(names[14], "fields_updated");
  EXPECT_EQ(names.back(), "id");
  EXPECT_EQ(mav::full_payload_size(def), 65u);
  // HIL_GPS: uint8 fix_type moves behind the 16-bit fields.
  const auto& gps = mav::message("HIL_GPS");
  const auto gps_order = mav::wire_order(gps);
  EXPECT_EQ(std::string(gps.fields[gps_order[0]].name), "time_usec");
  EXPECT_EQ(std::string(gps.fields[gps_order[11]].name), "fix_type");
  EXPECT_EQ(std::string(gps.fields[gps_order[12]].name), "satellites_visible");
}

TEST(MavlinkFrame, HeartbeatEncodesToTheBytesComputedByHand) {
  mav::Message hb(mav::message("HEARTBEAT"));
  hb.set("type", 2);          // MAV_TYPE_QUADROTOR
  hb.set("autopilot", 12);    // MAV_AUTOPILOT_PX4
  hb.set("custom_mode", 0x01020304);
  hb.set("mavlink_version", 3);
  const auto frame = mav::encode_frame(hb, {7, 1, 200});
  // Payload: custom_mode (uint32 first), then type, autopilot, base_mode, system_status, mavlink_version.
  const std::vector<uint8_t> head = {0xFD, 9, 0, 0, 7, 1, 200, 0, 0, 0, 0x04, 0x03, 0x02, 0x01, 2, 12, 0, 0, 3};
  ASSERT_EQ(frame.size(), head.size() + 2);
  EXPECT_TRUE(std::equal(head.begin(), head.end(), frame.begin()));
  uint16_t crc = mav::x25_crc(std::span<const uint8_t>(head).subspan(1));
  const uint8_t extra = 50;
  crc = mav::x25_crc(std::span<const uint8_t>(&extra, 1), crc);
  EXPECT_EQ(frame[19], crc & 0xFF);
  EXPECT_EQ(frame[20], crc >> 8);
}

TEST(MavlinkFrame, TrailingZerosAreCutOnSendingAndFilledOnReceiving) {
  mav::Message m(mav::message("HIL_SENSOR"));
  m.set("time_usec", 123456789);
  const auto frame = mav::encode_frame(m, {});
  EXPECT_EQ(frame[1], 4);  // 123456789 = 0x075BCD15: four non-zero bytes, the rest cut
  mav::FrameParser parser;
  parser.feed(frame);
  const auto r = parser.next();
  ASSERT_TRUE(r && r->kind == mav::Received::Kind::message);
  EXPECT_EQ(r->message->get("time_usec"), 123456789);
  EXPECT_EQ(r->message->get("zacc"), 0);
  EXPECT_EQ(r->message->get("id"), 0);
  // An all-zero message keeps one byte.
  EXPECT_EQ(mav::encode_frame(mav::Message(mav::message("HIL_SENSOR")), {})[1], 1);
}

TEST(MavlinkFrame, EveryFieldRoundTripsAndACorruptedByteIsRejectedByCrc) {
  for (const auto& def : mav::messages()) {
    mav::Message m(def);
    size_t k = 0;
    for (const auto& field : def.fields)
      for (size_t i = 0; i < field.array_length; ++i, ++k)
        m.set(field.name, field.type == mav::FieldType::f32 ? 0.1f * (k + 1) : double((k * 37 + 11) % 100 + 1), i);
    const auto frame = mav::encode_frame(m, {9, 1, 1});
    mav::FrameParser parser;
    parser.feed(frame);
    const auto r = parser.next();
    ASSERT_TRUE(r && r->kind == mav::Received::Kind::message) << def.name;
    EXPECT_EQ(r->message->values(), m.values()) << def.name;
    EXPECT_EQ(r->header.sequence, 9);
    for (size_t at = 1; at < frame.size(); ++at) {
      auto bad = frame;
      bad[at] ^= 0x20;
      mav::FrameParser p;
      p.feed(bad);
      bool accepted = false;
      while (auto got = p.next()) accepted |= got->kind == mav::Received::Kind::message && got->message_id == def.id;
      // A flipped length or id byte may also make the frame incomplete or unknown: never accepted.
      EXPECT_FALSE(accepted) << def.name << " byte " << at;
    }
  }
}

TEST(MavlinkFrame, ASignedFrameIsAcceptedWithItsSignatureIgnored) {
  mav::Message m(mav::message("NAMED_VALUE_FLOAT"));
  m.set_text("name", "RCL_WARN");
  m.set("value", 0.5);
  auto frame = mav::encode_frame(m, {});
  frame[2] = mav::kIncompatSigned;  // the flag is part of the CRC: recompute it
  const size_t payload_end = mav::kHeaderBytes + frame[1];
  uint16_t crc = mav::x25_crc(std::span<const uint8_t>(frame).subspan(1, payload_end - 1));
  crc = mav::x25_crc(std::span<const uint8_t>(&m.def().crc_extra, 1), crc);
  frame[payload_end] = crc & 0xFF;
  frame[payload_end + 1] = crc >> 8;
  for (int i = 0; i < 13; ++i) frame.push_back(static_cast<uint8_t>(0xA0 + i));  // link id, timestamp, signature
  mav::FrameParser parser;
  parser.feed(std::span<const uint8_t>(frame).first(frame.size() - 1));
  EXPECT_FALSE(parser.next());  // waits for the whole signature
  parser.feed(std::span<const uint8_t>(frame).last(1));
  const auto r = parser.next();
  ASSERT_TRUE(r && r->kind == mav::Received::Kind::message);
  EXPECT_TRUE(r->is_signed);
  EXPECT_EQ(r->message->text("name"), "RCL_WARN");
  EXPECT_EQ(r->message->get("value"), 0.5);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(MavlinkFrame, GarbageIsReportedAndUnknownIdsAreSkippedWhole) {
  mav::Message m(mav::message("HEARTBEAT"));
  const auto good = mav::encode_frame(m, {});
  std::vector<uint8_t> stream = {0x01, 0x02, 0x03};
  // A frame of message id 300 (not in the table), 2-byte payload.
  const std::vector<uint8_t> unknown = {0xFD, 2, 0, 0, 0, 1, 1, 0x2C, 0x01, 0, 0xAA, 0xBB, 0x12, 0x34};
  stream.insert(stream.end(), unknown.begin(), unknown.end());
  stream.insert(stream.end(), good.begin(), good.end());
  mav::FrameParser parser;
  parser.feed(stream);
  auto r = parser.next();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->kind, mav::Received::Kind::garbage);
  EXPECT_EQ(r->skipped_bytes, 3u);
  r = parser.next();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->kind, mav::Received::Kind::unknown);
  EXPECT_EQ(r->message_id, 300u);
  r = parser.next();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->kind, mav::Received::Kind::message);
  EXPECT_FALSE(parser.next());
}

TEST(MavlinkFrame, RandomBytesWithFramesInsideFedInPiecesNeverYieldACorruptedMessage) {
  // Random bytes (many 0xFD), whole frames spliced in, one bit flipped, fed in
  // pieces of 1..40 bytes: every message that comes out is one of the frames
  // put in, whole (run under ASan/UBSan, no read goes out of bounds).
  std::mt19937 rng(1);
  std::vector<std::vector<uint8_t>> frames;
  for (const auto& def : mav::messages()) {
    mav::Message m(def);
    m.set(def.fields[0].name, 7);
    frames.push_back(mav::encode_frame(m, {}));
  }
  size_t messages = 0;
  for (int round = 0; round < 20000; ++round) {
    std::vector<uint8_t> bytes;
    const int n = static_cast<int>(rng() % 300);
    for (int i = 0; i < n; ++i) {
      if (rng() % 50 == 0) {
        const auto& f = frames[rng() % frames.size()];
        bytes.insert(bytes.end(), f.begin(), f.end());
      } else {
        bytes.push_back(rng() % 4 == 0 ? 0xFD : static_cast<uint8_t>(rng()));
      }
    }
    if (!bytes.empty() && rng() % 2) bytes[rng() % bytes.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    mav::FrameParser parser;
    for (size_t at = 0; at < bytes.size();) {
      const size_t k = std::min<size_t>(bytes.size() - at, 1 + rng() % 40);
      parser.feed(std::span<const uint8_t>(bytes.data() + at, k));
      at += k;
      while (auto r = parser.next()) {
        if (r->kind != mav::Received::Kind::message) continue;
        ++messages;
        // A message with a good CRC is one of the frames put in: its first field is 7, the others 0.
        EXPECT_EQ(r->message->values().front(), 7) << r->message->def().name;
      }
    }
  }
  EXPECT_GT(messages, 1000u);
}
