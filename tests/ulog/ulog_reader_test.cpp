// The ULog reader against files built here byte by byte and by UlogWriter:
// nested formats, multi-instance topics, trailing padding left out, appended
// data, sync, dropouts, logged strings, removed subscriptions, and the bounds.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "recoil/px4/identify.hpp"
#include "recoil/px4/ulog_reader.hpp"
#include "recoil/px4/ulog_writer.hpp"
#include "test_support.hpp"

using namespace recoil::px4;

namespace {

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}
std::string message(char type, const std::string& payload) {
  std::string m;
  put<uint16_t>(m, static_cast<uint16_t>(payload.size()));
  m += type;
  return m + payload;
}
std::string header() {
  std::string h("ULog\x01\x12\x35\x01", 8);
  put<uint64_t>(h, 1234);
  return h;
}
std::string flag_bits(uint8_t incompat0, uint64_t appended_offset) {
  std::string p(16, '\0');
  p[8] = static_cast<char>(incompat0);
  put<uint64_t>(p, appended_offset);
  put<uint64_t>(p, 0);
  put<uint64_t>(p, 0);
  return message('B', p);
}
std::string subscribe(uint8_t multi, uint16_t id, const std::string& name) {
  std::string p;
  put<uint8_t>(p, multi);
  put<uint16_t>(p, id);
  return message('A', p + name);
}
std::string data(uint16_t id, uint64_t t, float v) {
  std::string p;
  put<uint16_t>(p, id);
  put<uint64_t>(p, t);
  put<float>(p, v);
  return message('D', p);
}

}  // namespace

TEST(UlogReader, ReadsWhatTheWriterWritesNestedMultiInstanceWithLogsAndSync) {
  std::ostringstream out;
  UlogWriter w(out, 42);
  w.info("sys_name", "recoil");
  w.info("ver_data_format", 1);
  w.parameter("MPC_THR_HOVER", 0.5f);
  w.format("pair:float a;float b;");
  w.format("wrapper:uint64_t timestamp;pair[2] pairs;uint8_t flag;uint8_t[3] _padding0;");
  const uint16_t first = w.subscribe("wrapper", 0), second = w.subscribe("wrapper", 1);
  struct __attribute__((packed)) Wrapper {
    uint64_t timestamp;
    float pairs[4];
    uint8_t flag;
  };
  for (int k = 0; k < 3; ++k) {
    const Wrapper m{static_cast<uint64_t>(1000 * k), {1.f * k, 2.f, 3.f, 4.f}, 7};
    w.record(first, m);  // the trailing padding left out, as PX4 does
    w.record(second, m);
  }
  w.log(kUlogLevelWarning, 2000, "a warning");
  w.sync();
  const UlogFile f = parse_ulog(out.str(), "mem.ulg");
  EXPECT_EQ(f.start_timestamp_us, 42u);
  EXPECT_EQ(f.info.at("sys_name"), "recoil");
  EXPECT_DOUBLE_EQ(f.parameters.at("MPC_THR_HOVER"), 0.5);
  ASSERT_EQ(f.topics.size(), 2u);
  EXPECT_EQ(f.topic("wrapper", 1)->multi_id, 1);
  const UlogTopic& t = *f.topic("wrapper", 0);
  EXPECT_EQ(t.format->size, 8u + 16u + 1u);  // trailing padding excluded
  ASSERT_EQ(t.count(), 3u);
  EXPECT_EQ(t.column("pairs[0].a"), (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(t.column("pairs[1].b")[2], 4.0);
  EXPECT_EQ(t.column("flag")[1], 7.0);
  EXPECT_EQ(t.timestamps_us()[2], 2000u);
  EXPECT_FALSE(t.has("_padding0[0]"));
  EXPECT_THROW(t.column("nope"), UlogError);
  ASSERT_EQ(f.log_lines.size(), 1u);
  EXPECT_EQ(f.log_lines[0].text, "a warning");
  EXPECT_EQ(f.log_lines[0].timestamp_us, 2000u);
  EXPECT_EQ(f.sync_count, 1u);
}

TEST(UlogReader, ReadsAppendedDataDropoutsAndRemovedSubscriptions) {
  std::string file = header();
  const std::string defs = message('F', "x:uint64_t timestamp;float v;");
  // The appended offset points past the main data: header + flags (43 bytes) + definitions + the main messages.
  std::string main = subscribe(0, 0, "x") + data(0, 10, 1.f) + message('O', std::string("\x05\x00", 2)) + data(0, 20, 2.f);
  const uint64_t appended_at = file.size() + 43 + defs.size() + main.size();
  file += flag_bits(kUlogIncompatDataAppended, appended_at) + defs + main;
  ASSERT_EQ(file.size(), appended_at);
  std::string removal;
  put<uint16_t>(removal, 0);
  file += data(0, 30, 3.f) + message('R', removal);
  const UlogFile f = parse_ulog(file, "appended.ulg");
  EXPECT_TRUE(f.has_appended_data);
  EXPECT_EQ(f.topic("x")->column("v"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(f.dropout_count, 1u);
  EXPECT_EQ(f.dropout_ms, 5u);
}

TEST(UlogReader, RefusesUnknownIncompatibleFlagsSelfNestingAndUnsubscribedData) {
  const std::string defs = message('F', "x:uint64_t timestamp;float v;");
  EXPECT_THROW(parse_ulog(header() + flag_bits(0x02, 0) + defs, "f.ulg"), UlogError);
  try {
    parse_ulog(header() + message('F', "loop:uint64_t timestamp;loop inner;") + subscribe(0, 0, "loop"), "loop.ulg");
    FAIL() << "a format that contains itself was read";
  } catch (const UlogError& e) {
    EXPECT_NE(std::string(e.what()).find("loop.ulg: format 'loop' nests more than"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_ulog(header() + defs + subscribe(0, 0, "x") + data(1, 0, 0), "f.ulg"), UlogError);
  EXPECT_THROW(parse_ulog(header() + defs + subscribe(0, 0, "y"), "f.ulg"), UlogError);
  // A data message shorter than its format's fields.
  std::string short_payload;
  put<uint16_t>(short_payload, 0);
  put<uint32_t>(short_payload, 0);
  EXPECT_THROW(parse_ulog(header() + defs + subscribe(0, 0, "x") + message('D', short_payload), "f.ulg"), UlogError);
}

// A real log with bytes changed at random places (a fixed sequence): every
// mutant is read or refused with a UlogError, never a crash (run under the
// sanitizers in the sanitizer build), and the records never outgrow the file.
TEST(UlogReader, MutatedRealLogIsReadOrRefusedNeverCrashes) {
  const std::string path = recoil::test::source_path("tests/fixtures/px4_logs/sample_log_small.ulg");
  std::ifstream in(path, std::ios::binary);
  const std::string original((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(original.size(), 100000u);
  const UlogFile clean = parse_ulog(original, path);
  EXPECT_EQ(clean.topics.size(), 72u);
  EXPECT_NO_THROW(identify(clean, IdentifyOptions{.mass_kg = 1.5}));
  uint64_t state = 12345, refused = 0;
  auto next = [&state] { return (state = state * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
  for (int k = 0; k < 200; ++k) {
    std::string mutant = original;
    for (int b = 0; b < 4; ++b) mutant[next() % (k % 2 ? 200000 : mutant.size())] = static_cast<char>(next());
    if (k % 5 == 0) mutant.resize(next() % mutant.size());
    try {
      const UlogFile f = parse_ulog(mutant, "mutant.ulg");
      size_t stored = 0;
      for (const UlogTopic& t : f.topics) stored += t.records.size();
      EXPECT_LE(stored, mutant.size());
      if (k % 10 == 1) identify(f, IdentifyOptions{.mass_kg = 2});  // estimates from a damaged log: no crash either
    } catch (const UlogError& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).rfind("mutant.ulg: ", 0), 0u) << e.what();
    }
  }
  EXPECT_GT(refused, 0u);
}
