// The golden-file comparison, on tables small enough to check by hand.
#include "golden_table.hpp"

#include <gtest/gtest.h>

namespace {

using namespace recoil::regression;

const char* kGolden =
    "policy,p_x,crashed,wall_s\n"
    "Nominal,5.5,8,1.0\n"
    "IT-Policy,0.031,0,2.0\n";

ToleranceRules rules() {
  ToleranceRules r;
  r.fallback = {0, 1e-3, false, "test"};
  r.columns["crashed"] = {0, 0, false, "count"};
  r.columns["wall_s"] = {0, 0, true, "timing"};
  return r;
}

TEST(GoldenTable, IdenticalTablesMatchAndCountTheComparedValues) {
  const Table t = parse_csv(kGolden, "t");
  const Comparison c = compare_tables(t, t, {"policy"}, rules());
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.cells_compared, 6u);  // policy, p_x, crashed per row; wall_s ignored
}

TEST(GoldenTable, DifferenceWithinRelativeToleranceAndIgnoredColumnsPass) {
  // 0.031 × 1e-3 = 3.1e-5 allowed; 0.03102 is 2e-5 away. wall_s is ignored.
  const Table now = parse_csv("policy,p_x,crashed,wall_s\nNominal,5.5,8,9\nIT-Policy,0.03102,0,7\n", "now");
  EXPECT_TRUE(compare_tables(parse_csv(kGolden, "g"), now, {"policy"}, rules()).ok());
}

TEST(GoldenTable, DifferenceBeyondToleranceIsReportedWithRowColumnAndSize) {
  const Table now = parse_csv("policy,p_x,crashed,wall_s\nNominal,5.5,7,1\nIT-Policy,0.026,0,2\n", "now");
  const Comparison c = compare_tables(parse_csv(kGolden, "g"), now, {"policy"}, rules());
  ASSERT_EQ(c.failures.size(), 2u);
  // An exact column that moved is worse than any finite excess over a tolerance.
  EXPECT_EQ(c.failures[0].column, "crashed");
  EXPECT_EQ(c.failures[1].column, "p_x");
  EXPECT_EQ(c.failures[1].row_key, "policy=IT-Policy");
  EXPECT_NEAR(c.failures[1].abs_diff, 0.005, 1e-15);
  EXPECT_NEAR(c.failures[1].rel_diff, 0.005 / 0.031, 1e-12);
  const std::string report = c.report("metrics.csv");
  EXPECT_NE(report.find("2 of 6 values beyond tolerance"), std::string::npos) << report;
  EXPECT_NE(report.find("policy=IT-Policy"), std::string::npos) << report;
  EXPECT_NE(report.find("0.031"), std::string::npos) << report;
  EXPECT_NE(report.find("0.026"), std::string::npos) << report;
  EXPECT_NE(report.find("exact"), std::string::npos) << report;
}

TEST(GoldenTable, MissingAndNewRowsAndColumnsAreStructuralDifferences) {
  const Table now = parse_csv("policy,p_x,crashed,wall_s,lost\nNominal,5.5,8,1,8\nI-Policy,0.2,0,1,0\n", "now");
  const Comparison c = compare_tables(parse_csv(kGolden, "g"), now, {"policy"}, rules());
  EXPECT_FALSE(c.ok());
  const std::string report = c.report("metrics.csv");
  EXPECT_NE(report.find("column 'lost' is new"), std::string::npos) << report;
  EXPECT_NE(report.find("row policy=IT-Policy is gone"), std::string::npos) << report;
  EXPECT_NE(report.find("row policy=I-Policy is new"), std::string::npos) << report;
}

TEST(GoldenTable, NanEqualsNanInfEqualsInfButNanAgainstANumberFails) {
  const Table g = parse_csv("k,v\na,nan\nb,inf\nc,1\n", "g");
  EXPECT_TRUE(compare_tables(g, g, {"k"}, rules()).ok());
  const Table now = parse_csv("k,v\na,nan\nb,inf\nc,nan\n", "now");
  const Comparison c = compare_tables(g, now, {"k"}, rules());
  ASSERT_EQ(c.failures.size(), 1u);
  EXPECT_EQ(c.failures[0].row_key, "k=c");
}

TEST(GoldenTable, RowsAreMatchedByKeyNotByOrder) {
  const Table swapped = parse_csv("policy,p_x,crashed,wall_s\nIT-Policy,0.031,0,2.0\nNominal,5.5,8,1.0\n", "s");
  EXPECT_TRUE(compare_tables(parse_csv(kGolden, "g"), swapped, {"policy"}, rules()).ok());
}

TEST(GoldenTable, RaggedRowIsAnErrorWithItsLine) {
  try {
    parse_csv("a,b\n1,2\n3\n", "file.csv");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("file.csv:3"), std::string::npos) << e.what();
  }
}

TEST(GoldenTable, Fnv1a64OfKnownStrings) {
  // Reference values of 64-bit FNV-1a.
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
}

}  // namespace
