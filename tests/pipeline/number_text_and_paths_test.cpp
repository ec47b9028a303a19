// The one number formatter and the one path resolver, against texts worked
// out by hand (and printf's, which each style is defined to match).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>

#include "recoil/core/number_text.hpp"
#include "recoil/core/path_resolution.hpp"

namespace recoil {
namespace {

std::string printf_text(const char* format, int digits, double value) {
  char text[512];
  std::snprintf(text, sizeof text, format, digits, value);
  return text;
}

TEST(NumberText, ShortestIsTheShortestTextThatReadsBackAsTheSameDouble) {
  EXPECT_EQ(number_text(0.1), "0.1");
  EXPECT_EQ(number_text(30.0), "30");
  EXPECT_EQ(number_text(1e-5), "1e-05");
  EXPECT_EQ(number_text(-2.5), "-2.5");
  EXPECT_EQ(number_text(0.1 + 0.2), "0.30000000000000004");  // not 0.3: one ulp more
  EXPECT_EQ(number_text(std::nextafter(0.1, 1.0)), "0.10000000000000002");
  EXPECT_EQ(number_text(1e300), "1e+300");
}

TEST(NumberText, SignificantDigitsAreWhatPrintfsGWrites) {
  EXPECT_EQ(number_text(1048576, NumberFormat::significant(6)), "1.04858e+06");
  EXPECT_EQ(number_text(0.0001, NumberFormat::significant(6)), "0.0001");
  EXPECT_EQ(number_text(0.1, NumberFormat::significant(17)), "0.10000000000000001");
  EXPECT_EQ(number_text(2.0 / 3.0, NumberFormat::significant(9)), "0.666666667");
  EXPECT_EQ(number_text(100, NumberFormat::significant(3)), "100");
  for (double v : {0.0, -0.0, 1.5, 123456789.0, 6.02214076e23, 1.0 / 3.0, -7.25e-8})
    for (int digits : {3, 6, 9, 17})
      EXPECT_EQ(number_text(v, NumberFormat::significant(digits)), printf_text("%.*g", digits, v));
}

TEST(NumberText, SixSignificantDigitsAreWhatAStreamWritesByDefault) {
  for (double v : {0.1, 1048576.0, 1e-7, 3.0, 2.0 / 3.0}) {
    std::ostringstream stream;
    stream << v;
    EXPECT_EQ(number_text(v, NumberFormat::significant(6)), stream.str());
  }
}

TEST(NumberText, FixedDecimalsAreWhatPrintfsFWrites) {
  EXPECT_EQ(number_text(0.0425, NumberFormat::fixed(3)), "0.043");  // 0.0425 is 0.042500000000000003 as a double
  EXPECT_EQ(number_text(1.31, NumberFormat::fixed(2)), "1.31");
  EXPECT_EQ(number_text(3.4e-16, NumberFormat::fixed(3)), "0.000");
  EXPECT_EQ(number_text(12.5, NumberFormat::fixed(0)), "12");                            // to even, as printf
  EXPECT_EQ(number_text(1e300, NumberFormat::fixed(1)), printf_text("%.*f", 1, 1e300));  // 303 characters
  EXPECT_EQ(number_text(1e300, NumberFormat::fixed(1)).size(), 303u);
}

TEST(NumberText, NonFiniteValuesAreWrittenAsPrintfWritesThem) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (NumberFormat f : {NumberFormat::shortest(), NumberFormat::significant(6), NumberFormat::fixed(3)}) {
    EXPECT_EQ(number_text(inf, f), "inf");
    EXPECT_EQ(number_text(-inf, f), "-inf");
    EXPECT_EQ(number_text(nan, f), "nan");
    EXPECT_EQ(number_text(-nan, f), "-nan");
  }
}

TEST(NumberText, AppendingAddsToTheEndOfTheText) {
  std::string row = "x,";
  append_number(row, 0.25);
  row += ',';
  append_number_text(row, 1.0 / 3.0, NumberFormat::fixed(2));
  EXPECT_EQ(row, "x,0.25,0.33");
}

TEST(PathResolution, ARelativePathIsReadAgainstTheFolderOfItsFile) {
  EXPECT_EQ(resolve_near("/w/scenarios", "policies/a.pt"), "/w/scenarios/policies/a.pt");
  EXPECT_EQ(resolve_near("/w/scenarios", "../plugins/x.so"), "/w/plugins/x.so");
  EXPECT_EQ(resolve_near("/w/scenarios", "./a.toml"), "/w/scenarios/a.toml");
}

TEST(PathResolution, AnAbsolutePathStaysWhereItIsMadeLexicallyNormal) {
  EXPECT_EQ(resolve_near("/w/scenarios", "/data/p.pt"), "/data/p.pt");
  EXPECT_EQ(resolve_near("/w/scenarios", "/data/./runs/../p.pt"), "/data/p.pt");
}

TEST(PathResolution, TheFolderOfAFileIsAbsoluteWhateverTheWorkingFolder) {
  const std::string cwd = std::filesystem::current_path().string();
  EXPECT_EQ(folder_of_file("scenarios/a.toml"), cwd + "/scenarios");
  EXPECT_EQ(folder_of_file("a.toml"), cwd);
  EXPECT_EQ(folder_of_file("/w/scenarios/a.toml"), "/w/scenarios");
}

}  // namespace
}  // namespace recoil
