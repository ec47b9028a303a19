// The parts of the replay that need no browser: the MCAP writer's framing
// (against byte counts worked out by hand from the format), CRC-32 (against
// its published check value), the page's sample budget and the reading of a
// run folder.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "recoil/core/mcap_writer.hpp"
#include "recoil/pipeline/replay_input.hpp"
#include "test_support.hpp"

namespace {

using recoil::test::ScratchDir;

uint64_t u64_at(const std::string& b, size_t at) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}
uint32_t u32_at(const std::string& b, size_t at) { return static_cast<uint32_t>(u64_at(b.substr(at, 4) + std::string(4, '\0'), 0)); }

const std::string kMagic("\x89MCAP0\r\n", 8);

TEST(Crc32, MatchesTheStandardCheckValueAndRunsInPieces) {
  EXPECT_EQ(recoil::crc32("123456789"), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(recoil::crc32(""), 0u);
  const uint32_t first = recoil::crc32_update(0, "1234", 4);
  EXPECT_EQ(recoil::crc32_update(first, "56789", 5), 0xCBF43926u);
}

TEST(McapWriter, EmptyRecordingIsMagicHeaderDataEndStatisticsFooterMagic) {
  std::ostringstream out;
  recoil::McapWriter w(out, "", "x");
  w.finish();
  const std::string b = out.str();
  // magic 8, Header 1 + 8 + (4 + 0) + (4 + 1) = 18, Data End 1 + 8 + 4 = 13,
  // Statistics 1 + 8 + (8 + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4) = 55, one Summary Offset 1 + 8 + 17 = 26,
  // Footer 1 + 8 + 20 = 29, magic 8.
  ASSERT_EQ(b.size(), 8u + 18 + 13 + 55 + 26 + 29 + 8);
  EXPECT_EQ(b.substr(0, 8), kMagic);
  EXPECT_EQ(b.substr(b.size() - 8), kMagic);
  EXPECT_EQ(b[8], '\x01');
  EXPECT_EQ(u64_at(b, 9), 9u);  // the header's content length
  EXPECT_EQ(b[26], '\x0F');      // Data End right after the header
  EXPECT_EQ(u32_at(b, 35), recoil::crc32(b.substr(0, 26)));  // over every byte before it
  const size_t footer = b.size() - 8 - 29;
  EXPECT_EQ(b[footer], '\x02');
  EXPECT_EQ(u64_at(b, footer + 9), 39u);   // the summary starts after Data End: Statistics
  EXPECT_EQ(b[39], '\x0B');
  EXPECT_EQ(u64_at(b, footer + 17), 94u);  // then the Summary Offset records
  EXPECT_EQ(b[94], '\x0E');
  EXPECT_EQ(u32_at(b, footer + 25), recoil::crc32(b.substr(39, footer + 25 - 39)));
}

TEST(McapWriter, MessageGoesIntoAChunkWithItsIndexAndCounts) {
  std::ostringstream out;
  recoil::McapWriter w(out, "", "x");
  const uint16_t schema = w.add_schema("s", "jsonschema", "{}");
  const uint16_t channel = w.add_channel(schema, "/t", "json");
  EXPECT_EQ(schema, 1u);
  EXPECT_EQ(channel, 1u);
  w.write_message(channel, 5, "{\"a\":1}");
  w.finish();
  const std::string b = out.str();
  EXPECT_EQ(w.message_count(), 1u);
  ASSERT_EQ(b[26], '\x06');  // a Chunk after the header
  // Its records: Schema 1 + 8 + (2 + 5 + 14 + 6) = 36, Channel 1 + 8 + (2 + 2 + 6 + 8 + 4) = 31,
  // Message 1 + 8 + (2 + 4 + 8 + 8 + 7) = 38.
  const size_t records = 26 + 9 + 8 + 8 + 8 + 4 + 4 + 8;
  EXPECT_EQ(u64_at(b, 26 + 9 + 16), 36u + 31 + 38);  // uncompressed size
  EXPECT_EQ(u64_at(b, records - 8), 36u + 31 + 38);
  EXPECT_EQ(b[records], '\x03');
  EXPECT_EQ(b[records + 36], '\x04');
  EXPECT_EQ(b[records + 36 + 31], '\x05');
  EXPECT_EQ(u32_at(b, 26 + 9 + 24), recoil::crc32(b.substr(records, 105)));
  EXPECT_EQ(u64_at(b, 26 + 9), 5u);  // message start time
  EXPECT_EQ(b[records + 105], '\x07');  // the chunk's Message Index
  EXPECT_THROW(w.write_message(9, 0, ""), std::invalid_argument);
}

TEST(ReplayBudget, KeepsEveryEpisodeThatFitsAndNoneWhenOneDoesNot) {
  EXPECT_EQ(recoil::replay_episodes_that_fit(3, 8, 1000), 8u);  // the paper's run: 24 000 samples
  EXPECT_EQ(recoil::replay_episodes_that_fit(1, 3000, 50), 1000u);
  EXPECT_EQ(recoil::replay_episodes_that_fit(2, 100, 1000), 25u);
  EXPECT_EQ(recoil::replay_episodes_that_fit(3, 1, 60000), 0u);
}

const char* const kHeader =
    "policy,env,episode,step,t,px,py,pz,vx,vy,vz,qw,qx,qy,qz,wx,wy,wz,u_thrust,u_wx,u_wy,trigger,fd_x,fd_y,fd_z,"
    "rotor_1,rotor_2,rotor_3,rotor_4\n";

std::string row(const std::string& policy, int env, int step, double px) {
  std::ostringstream s;
  s << policy << ',' << env << ",0," << step << ',' << step * 0.02 << ',' << px << ",0.5,-0.25,0,0,0,1,0,0,0,0,0,0,2.5,0,0,"
    << (step == 1 ? 1 : 0) << ',' << (step == 2 ? -1000 : 0) << ",0,0,400,401,402,403\n";
  return s.str();
}

TEST(ReadRunFolder, ReadsAnEvalFolderWithItsPoliciesEpisodesAndLostFlags) {
  ScratchDir dir("eval");
  std::string csv = kHeader;
  for (int step = 0; step < 3; ++step) csv += row("a", 0, step, 0.125 * step) + row("a", 1, step, 1);
  for (int step = 0; step < 2; ++step) csv += row("b c", 0, step, 2) + row("b c", 1, step, 3);
  recoil::test::write_file(dir / "timeseries.csv", csv);
  recoil::test::write_file(dir / "episodes.csv", "policy,episode,steps,crashed\na,0,3,0\na,1,3,0\nb c,0,2,1\nb c,1,2,0\n");
  const recoil::ReplayData d = recoil::read_run_folder(dir.str());
  EXPECT_EQ(d.policies, (std::vector<std::string>{"a", "b c"}));
  EXPECT_EQ(d.episodes, (std::vector<std::string>{"episode 0", "episode 1"}));
  EXPECT_EQ(d.episodes_in_run, 2u);
  EXPECT_DOUBLE_EQ(d.dt_s, 0.02);
  ASSERT_EQ(d.tracks.size(), 4u);
  for (const auto& t : d.tracks) {
    EXPECT_EQ(t.rows.size(), t.policy == 0 ? 3u : 2u);
    // episodes.csv says which were lost, not the length.
    EXPECT_EQ(t.lost, t.policy == 1 && t.episode == 0) << t.policy << "/" << t.episode;
  }
  const recoil::TimeseriesRow& r = d.tracks[0].rows[2];
  EXPECT_EQ(r.step, 2u);
  EXPECT_EQ(r.position_m[0], 0.25);
  EXPECT_EQ(r.position_m[2], -0.25);
  EXPECT_EQ(r.force_body_n[0], -1000);
  EXPECT_EQ(r.rotor_speed_rad_s[3], 403);
  EXPECT_EQ(recoil::replay_decimation_note(d), "");
}

TEST(ReadRunFolder, KeepsTheFirstEpisodesThatFitAndSaysSo) {
  ScratchDir dir("many");
  std::string csv = kHeader;
  for (int env = 0; env < 10; ++env)
    for (int step = 0; step < 3; ++step) csv += row("a", env, step, env);
  recoil::test::write_file(dir / "timeseries.csv", csv);
  const recoil::ReplayData d = recoil::read_run_folder(dir.str(), 12);  // 4 episodes of 3 steps
  ASSERT_EQ(d.tracks.size(), 4u);
  EXPECT_EQ(d.tracks[3].rows[0].position_m[0], 3);
  EXPECT_EQ(d.episodes_in_run, 10u);
  EXPECT_CONTAINS(recoil::replay_decimation_note(d), "shows the first 4 of 10 episodes");
}

TEST(ReadRunFolder, RefusesFoldersWithoutRowsNamingWhatIsMissing) {
  ScratchDir dir("bad");
  auto message = [](const std::string& folder) {
    try {
      recoil::read_run_folder(folder);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_CONTAINS(message(dir / "nowhere"), "no such folder");
  EXPECT_CONTAINS(message(dir.str()), "no timeseries.csv");
  recoil::test::write_file(dir / "timeseries.csv", kHeader);
  EXPECT_CONTAINS(message(dir.str()), "no rows (an empty run)");
  recoil::test::write_file(dir / "timeseries.csv", std::string(kHeader) + "a,0,0,0,zero" + std::string(24, ',') + "\n");
  EXPECT_CONTAINS(message(dir.str()), "timeseries.csv:2: 'zero' is not a number");
}

}  // namespace
