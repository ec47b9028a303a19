// train.eval_every's best policy (best_evaluation_policy.hpp): the highest
// eval_return is kept, named by its epoch, and a resume continues from it.
#include "recoil/learning/best_evaluation_policy.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "learning_fixture.hpp"

namespace recoil::learning {
namespace {

namespace fs = std::filesystem;

// Stands in for the trainer's policy writer: the file holds the epoch it is for.
struct Saver {
  std::vector<uint32_t> saved;
  uint32_t epoch = 0;
  std::function<void(const std::string&)> at(uint32_t e) {
    epoch = e;
    return [this](const std::string& path) {
      std::ofstream(path) << "epoch " << epoch;
      saved.push_back(epoch);
    };
  }
};

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

TEST(BestEvaluationPolicy, KeepsTheHighestReturnAndNamesItsEpoch) {
  const std::string out = test::scratch_folder("run");
  Saver saver;
  BestEvaluationPolicy best(out, 0, 16);
  EXPECT_TRUE(best.offer({2, -5.0}, saver.at(2)));
  EXPECT_TRUE(best.offer({4, 3.5}, saver.at(4)));
  EXPECT_FALSE(best.offer({6, 1.0}, saver.at(6)));
  EXPECT_FALSE(best.offer({8, 3.5}, saver.at(8)));  // a tie: the earlier stays
  EXPECT_FALSE(best.offer({9, std::numeric_limits<double>::quiet_NaN()}, saver.at(9)));
  EXPECT_EQ(saver.saved, (std::vector<uint32_t>{2, 4}));
  ASSERT_TRUE(best.best());
  EXPECT_EQ(best.best()->epoch, 4u);
  EXPECT_EQ(first_line(out + "/policy_best.pt"), "epoch 4");
  const auto record = read_best_evaluation_record(out);
  ASSERT_TRUE(record);
  EXPECT_EQ(record->epoch, 4u);
  EXPECT_EQ(record->eval_return, 3.5);
}

TEST(BestEvaluationPolicy, AResumeContinuesFromItsRecordAndForgetsLaterOnes) {
  const std::string out = test::scratch_folder("run");
  Saver saver;
  {
    BestEvaluationPolicy best(out, 0, 16);
    best.offer({10, 7.0}, saver.at(10));
  }
  {
    BestEvaluationPolicy resumed(out, 10, 16);  // the record is the checkpoint's
    ASSERT_TRUE(resumed.best());
    EXPECT_EQ(resumed.best()->epoch, 10u);
    EXPECT_FALSE(resumed.offer({12, 6.0}, saver.at(12)));
  }
  {
    BestEvaluationPolicy earlier(out, 8, 16);  // the record came after the checkpoint at 8
    EXPECT_FALSE(earlier.best());
    EXPECT_FALSE(fs::exists(out + "/policy_best.pt"));
    EXPECT_TRUE(earlier.offer({10, 6.0}, saver.at(10)));
  }
  BestEvaluationPolicy fresh(out, 0, 16);  // a new training forgets the folder's
  EXPECT_FALSE(fresh.best());
  EXPECT_FALSE(fs::exists(out + "/policy_best.pt"));
  EXPECT_FALSE(fs::exists(out + "/policy_best.toml"));
}

}  // namespace
}  // namespace recoil::learning
