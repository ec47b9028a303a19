// What the evaluation figures show, apart from the drawing: the zoom window
// around the shot, which policies set the ranges, and the "largest
// deviation" moment of the snapshot strip.
#include <gtest/gtest.h>

#include <limits>

#include "recoil/pipeline/figures.hpp"

namespace {

namespace pipeline = recoil::pipeline;
const double kInf = std::numeric_limits<double>::infinity();

TEST(FigureChoices, TheZoomRunsFromOneSecondBeforeTheWarningToFourAfterTheShotInsideTheEpisode) {
  auto w = pipeline::shot_zoom_window(3.0, 3.5, 10.0);
  EXPECT_DOUBLE_EQ(w.begin_s, 2.0);
  EXPECT_DOUBLE_EQ(w.end_s, 7.5);
  w = pipeline::shot_zoom_window(0.4, 8.0, 10.0);  // clipped at both ends
  EXPECT_DOUBLE_EQ(w.begin_s, 0.0);
  EXPECT_DOUBLE_EQ(w.end_s, 10.0);
  w = pipeline::shot_zoom_window(kInf, kInf, 10.0);  // no shot: the whole episode
  EXPECT_DOUBLE_EQ(w.begin_s, 0.0);
  EXPECT_DOUBLE_EQ(w.end_s, 10.0);
}

TEST(FigureChoices, ALostAirframeNeitherSetsTheRangesNorThePeakUnlessAllWereLost) {
  recoil::EpisodeTrace stayed, lost;
  stayed.position_m = {{0, 0, 0}, {0.1, 0, 0}, {0.3, 0, 0.4}, {0.2, 0, 0}};  // 0.5 m at step 2
  lost.position_m = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {5, 0, 0}};
  lost.crashed = true;
  EXPECT_EQ(pipeline::traces_that_set_ranges({&stayed, &lost}), (std::vector<bool>{true, false}));
  EXPECT_EQ(pipeline::traces_that_set_ranges({&lost, &lost}), (std::vector<bool>{true, true}));
  EXPECT_EQ(pipeline::largest_deviation_step({&stayed}, 0), 2u);
  EXPECT_EQ(pipeline::largest_deviation_step({&stayed, &lost}, 0), 3u);
  EXPECT_EQ(pipeline::largest_deviation_step({&stayed}, 3), 3u);  // at or after the shot's step only
  EXPECT_EQ(pipeline::largest_deviation_step({}, 1), 1u);
}

}  // namespace
