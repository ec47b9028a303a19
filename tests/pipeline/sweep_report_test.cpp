// The sweep report's grouping on a small typed input: jobs grouped by their
// labels without the seed, in job order; mean ± sample std over seeds by
// hand; recovery over the seeds that settled; counts summed; the two-axis grid.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "recoil/pipeline/sweep_report.hpp"

namespace {

namespace pipeline = recoil::pipeline;

pipeline::FinishedJob job(std::vector<std::pair<std::string, std::string>> labels, double p_norm, double effort,
                          double recovery_s, double lost) {
  pipeline::FinishedJob j;
  j.labels = std::move(labels);
  j.metrics = {{"p_x", p_norm},   {"p_y", 0}, {"p_z", 0}, {"p_norm", p_norm}, {"effort", effort},
               {"recovery_s", recovery_s}, {"episodes", 8}, {"lost", lost}, {"p_norm_std", 123}};
  return j;
}

const double kInf = std::numeric_limits<double>::infinity();

TEST(SweepReport, GroupsBySeedlessLabelsInJobOrderWithHandComputedSpreads) {
  const pipeline::SweepTable table = pipeline::group_sweep_results({
      job({{"kind", "IT"}, {"seed", "1"}}, 0.1, 100, 1.0, 0),
      job({{"kind", "Nominal"}, {"seed", "1"}}, 0.8, 150, kInf, 5),
      job({{"kind", "IT"}, {"seed", "2"}}, 0.3, 200, kInf, 1),
      job({{"kind", "IT"}, {"seed", "3"}}, 0.5, 300, 2.0, 0),
  });
  ASSERT_EQ(table.axes, std::vector<std::string>{"kind"});
  ASSERT_EQ(table.groups.size(), 2u);
  const pipeline::SweepGroup& it = table.groups[0];
  EXPECT_EQ(it.labels, (std::vector<std::pair<std::string, std::string>>{{"kind", "IT"}}));
  EXPECT_EQ(it.seeds(), 3u);
  // p_norm 0.1, 0.3, 0.5: mean 0.3, std √((0.04 + 0 + 0.04) / 2) = 0.2.
  EXPECT_NEAR(it.spread_of("p_norm").mean, 0.3, 1e-15);
  EXPECT_NEAR(it.spread_of("p_norm").std, 0.2, 1e-15);
  // effort 100, 200, 300: mean 200, std 100.
  EXPECT_DOUBLE_EQ(it.spread_of("effort").mean, 200);
  EXPECT_DOUBLE_EQ(it.spread_of("effort").std, 100);
  // Recovery over the seeds that settled: 1 and 2 s → 1.5 ± √0.5.
  EXPECT_DOUBLE_EQ(it.spread_of("recovery_s").mean, 1.5);
  EXPECT_NEAR(it.spread_of("recovery_s").std, std::sqrt(0.5), 1e-15);
  EXPECT_EQ(it.total("lost"), 1);
  EXPECT_EQ(it.total("episodes"), 24);
  EXPECT_EQ(it.metrics.count("p_norm_std"), 0u);  // a job's own spread is not averaged
  EXPECT_EQ(table.groups[1].seeds(), 1u);
  EXPECT_DOUBLE_EQ(table.groups[1].spread_of("p_norm").std, 0.0);

  const std::string markdown = pipeline::sweep_markdown(table);
  EXPECT_NE(markdown.find("| IT | 3 | 0.300 ± 0.200 |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| 1 of 24 |"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| Nominal | 1 | 0.800 ± 0.000 |"), std::string::npos) << markdown;
  std::ostringstream csv;
  pipeline::write_summary_csv(csv, table);
  EXPECT_EQ(csv.str().substr(0, csv.str().find('\n')),
            "kind,seeds,p_x,p_x_std,p_y,p_y_std,p_z,p_z_std,p_norm,p_norm_std,effort,effort_std,peak_m,peak_m_std,"
            "recovery_s,recovery_s_std,pitch_at_shot_deg,pitch_at_shot_deg_std,episodes,lost");
  EXPECT_NE(csv.str().find("\nNominal,1,"), std::string::npos);
}

TEST(SweepReport, TwoAxesGiveAGridOfMeansWithADashForAnEmptyCell) {
  const pipeline::SweepTable table = pipeline::group_sweep_results({
      job({{"H", "H0"}, {"Tt", "Tt0.1"}, {"seed", "1"}}, 0.3, 200, 1, 0),
      job({{"H", "H0"}, {"Tt", "Tt0.1"}, {"seed", "2"}}, 0.4, 240, 1, 0),
      job({{"H", "H0"}, {"Tt", "Tt0.5"}, {"seed", "1"}}, 0.2, 150, 1, 0),
      job({{"H", "H10"}, {"Tt", "Tt0.1"}, {"seed", "1"}}, 0.25, 300, 1, 0),
  });
  ASSERT_EQ(table.axes, (std::vector<std::string>{"H", "Tt"}));
  EXPECT_EQ(table.groups.size(), 3u);
  const std::string markdown = pipeline::sweep_markdown(table);
  EXPECT_NE(markdown.find("| H \\ Tt | Tt0.1 | Tt0.5 |\n"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| H0 | 0.350 / 220 | 0.200 / 150 |\n"), std::string::npos) << markdown;
  EXPECT_NE(markdown.find("| H10 | 0.250 / 300 | – |\n"), std::string::npos) << markdown;
}

}  // namespace
