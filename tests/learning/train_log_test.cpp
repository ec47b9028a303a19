// train_log.csv and the progress lines (train_log.hpp), apart from any training.
#include "recoil/learning/train_log.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "learning_fixture.hpp"

namespace recoil::learning {
namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

size_t fields(const std::string& line) {
  size_t n = 1;
  for (char c : line) n += c == ',';
  return n;
}

EpochReport example_report() {
  EpochReport r;
  r.epoch = 7;
  r.samples = 229376;
  r.wall_s = 12.5;
  r.mean_return = -3.25;
  r.mean_episode_length = 812.5;
  r.episodes = 31;
  r.policy_loss = 0.015625;
  r.value_loss = 1.0 / 3.0;
  r.entropy = 2.5;
  r.kl = 0.0078125;
  r.learning_rate = 3e-3;
  r.sim_s = 0.75;
  r.inference_s = 0.125;
  r.update_s = 0.625;
  return r;
}

TEST(TrainLog, ARowHoldsEveryColumnInTheHeadersOrder) {
  EXPECT_EQ(fields(kTrainLogColumns), 21u);
  EpochReport r = example_report();
  EXPECT_EQ(train_log_row(r),
            "7,229376,12.5,-3.25,812.5,31,0.015625,0.333333333,2.5,0.0078125,0.003,0.75,0.125,0.625,nan,nan,nan,nan,nan,nan,nan\n");
  r.eval_return = 41.0;
  r.quality_p_x_m = 0.0625;
  r.quality_lost = 0;
  r.quality_aim_error_deg = 2.25;
  r.quality_p_norm_m = 0.125;
  r.quality_worst_aim_error_deg = 4.75;
  r.quality_target_ratio = 1.0625;
  const std::string row = train_log_row(r);
  EXPECT_EQ(fields(row.substr(0, row.size() - 1)), 21u);
  EXPECT_EQ(row.substr(row.size() - 36), ",41,0.0625,0,2.25,0.125,4.75,1.0625\n");
  EXPECT_EQ(train_log_number(std::numeric_limits<double>::infinity()), "nan");
}

TEST(TrainLog, AFreshLogIsTheHeaderAndAResumedOneKeepsTheRowsUpToItsCheckpoint) {
  const std::string path = test::scratch_folder("log") + "/train_log.csv";
  std::string rows;
  for (uint32_t e = 1; e <= 5; ++e) {
    EpochReport r = example_report();
    r.epoch = e;
    rows += train_log_row(r);
  }
  const std::string header = std::string(kTrainLogColumns) + "\n";
  std::ofstream(path) << header << rows;
  {
    TrainLog log(path, 3);  // resumed at epoch 3: rows 4 and 5 came after the checkpoint
    EpochReport r = example_report();
    r.epoch = 4;
    log.append(r);
  }
  std::string expected = header;
  for (uint32_t e = 1; e <= 4; ++e) {
    EpochReport r = example_report();
    r.epoch = e;
    expected += train_log_row(r);
  }
  EXPECT_EQ(read(path), expected);
  { TrainLog fresh(path, 0); }
  EXPECT_EQ(read(path), header);
}

// A training started before the aim column existed, resumed: its kept rows
// gain "nan" for it, so every row has the header's cells.
TEST(TrainLog, AResumedLogOfAnEarlierVersionGetsNanInTheColumnsItLacked) {
  const std::string path = test::scratch_folder("old_log") + "/train_log.csv";
  const std::string columns = kTrainLogColumns;
  const std::string old_header = columns.substr(0, columns.find(",quality_aim_error_deg"));  // before both aim and ‖p‖
  std::ofstream(path) << old_header << "\n1,10,1,0,1,0,0,0,0,0,0,0,0,0,nan,0.5,0\n2,20,2,0,1,0,0,0,0,0,0,0,0,0,nan,nan,nan\n";
  { TrainLog log(path, 1); }
  EXPECT_EQ(read(path), columns + "\n1,10,1,0,1,0,0,0,0,0,0,0,0,0,nan,0.5,0,nan,nan,nan,nan\n");
}

TEST(TrainProgress, AQualityLineSaysTheAimAndWhetherItIsOffAim) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(quality_progress_line({1, 0.0625, 0, nan, false, nan}, 20),
            "recoil train:   quality check: p_x 0.0625 m, 0 lost; the best so far: epoch 20");
  EXPECT_EQ(quality_progress_line({1, 0.0625, 2, 3.5, true, 0.125, 6.25}, 20),
            "recoil train:   quality check: p_x 0.0625 m, |p| 0.1250 m, 2 lost, aim 3.50 deg (worst 6.25) (off aim); the "
            "best so far: epoch 20");
  // With train.quality_targets: the ratio and the target it misses by most.
  EXPECT_EQ(quality_progress_line({1, 0.0625, 0, 2.5, false, 0.125, 4.5, 1.25, "disturbance.0.config.shots=3"}, 20),
            "recoil train:   quality check: p_x 0.0625 m, |p| 0.1250 m, 0 lost, aim 2.50 deg (worst 4.50), target ratio "
            "1.250 (disturbance.0.config.shots=3); the best so far: epoch 20");
}

TEST(TrainLog, AnUnwritableLogIsAnErrorNamingIt) {
  const std::string folder = test::scratch_folder("blocked");
  std::filesystem::create_directories(folder + "/train_log.csv");  // a folder where the file goes
  EXPECT_THROW(TrainLog(folder + "/train_log.csv", 0), std::exception);
}

TEST(TrainProgress, TheLineSaysRateShareAndTimeLeft) {
  EXPECT_EQ(format_duration(3725.4), "1:02:05");
  EXPECT_EQ(format_duration(-1), "?");
  const EpochReport r = example_report();
  // 32768 samples in 0.5 s; sim 0.75 of 1.5 s; 3 epochs took 6 s, 13 of 20 remain: 26 s.
  EXPECT_EQ(progress_line(r, 20, 32768, 0.5, 6.0, 3),
            "recoil train: epoch 7/20  return    -3.25  length  812.5    65536 samples/s "
            "(sim 50%, inference  8%, update 42%)  lr 3.00e-03  kl 0.0078  ETA 0:00:26");
  EpochReport none = r;
  none.mean_return = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(progress_line(none, 20, 32768, 0.5, 6.0, 3).find("return        -  length      -"), std::string::npos);
  EXPECT_EQ(quality_progress_line({30, 0.04321, 2}, 30),
            "recoil train:   quality check: p_x 0.0432 m, 2 lost; the best so far: epoch 30");
  EXPECT_EQ(teacher_progress_line(0.75, 10), "recoil train:   teacher: 75% of the samples inside its range, weight 10");
}

}  // namespace
}  // namespace recoil::learning
