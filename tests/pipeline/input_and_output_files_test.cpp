// Every file recoil reads is a regular file of bounded size
// (recoil/core/input_file.hpp), every output folder is checked before the
// work (check_output_folder), and a lack of space is said in sizes that
// differ (shortfall_text). Each refusal is one line naming the file.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "recoil/core/diagnostics.hpp"
#include "recoil/core/input_file.hpp"
#include "recoil/core/output_file.hpp"
#include "recoil/core/table_reader.hpp"
#include "recoil/pipeline/eval_config.hpp"
#include "recoil/pipeline/replay_input.hpp"
#include "recoil/pipeline/robustness.hpp"
#include "recoil/pipeline/sweep.hpp"
#include "recoil/pipeline/sweep_results.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using recoil::test::ScratchDir;

// The first line of what `f` throws (a ScenarioError's first message).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const recoil::ScenarioError& e) {
    return e.messages().empty() ? std::string("(no message)") : e.messages().front();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "accepted";
}

void sparse_file(const std::string& path, uint64_t bytes) {
  recoil::test::write_file(path, "");
  fs::resize_file(path, bytes);  // nothing is written: a hole
}

TEST(InputFiles, EachKindHasItsLimitAndOnlyRegularFilesAreRead) {
  ScratchDir dir("limits");
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  sparse_file(dir / "limit.csv", recoil::kMaxCurveFileBytes);
  sparse_file(dir / "over.csv", recoil::kMaxCurveFileBytes + 1);
  EXPECT_NO_THROW(recoil::check_input_file(dir / "limit.csv", "force curve file", recoil::kMaxCurveFileBytes));
  EXPECT_EQ(error_of([&] { recoil::check_input_file(dir / "over.csv", "force curve file", recoil::kMaxCurveFileBytes); }),
            dir / "over.csv" + ": 16777217 bytes: too large for a force curve file (at most 16777216)");
  EXPECT_EQ(error_of([&] { recoil::read_input_file(dir / "pipe", "sweep file"); }),
            dir / "pipe" + ": is a device, pipe or socket, not a sweep file (a regular file)");
  EXPECT_EQ(error_of([&] { recoil::open_input_file("/dev/zero", "timeseries table", recoil::kMaxTimeseriesBytes); }),
            "/dev/zero: is a device, pipe or socket, not a timeseries table (a regular file)");
  EXPECT_EQ(error_of([&] { recoil::open_input_file(dir.str(), "training log", recoil::kMaxRunTableBytes); }),
            dir.str() + ": is a folder, not a training log");
  // A regular file whose size says 0 but which never ends (/proc): the read stops at the limit.
  EXPECT_EQ(error_of([&] { recoil::read_input_file("/proc/self/maps", "scenario file", 16); }),
            "/proc/self/maps: more than 16 bytes: too large for a scenario file");
  // The limits, as docs/scenarios.md lists them.
  EXPECT_EQ(recoil::kMaxScenarioFileBytes, 1u << 20);
  EXPECT_EQ(recoil::kMaxCurveFileBytes, 16u << 20);
  EXPECT_EQ(recoil::kMaxPolicyFileBytes, 256u << 20);
  EXPECT_EQ(recoil::kMaxCheckpointBytes, 1u << 30);
  EXPECT_EQ(recoil::kMaxRunTableBytes, 256u << 20);
  EXPECT_EQ(recoil::kMaxTimeseriesBytes, uint64_t{64} << 30);
}

TEST(InputFiles, EveryReaderOfThePipelineRefusesAFolderADeviceAndAPipeNamingTheFile) {
  ScratchDir dir("readers");
  ASSERT_EQ(::mkfifo((dir / "pipe.toml").c_str(), 0600), 0);
  fs::create_directories(dir / "folder.toml");
  const std::string device = "/dev/zero: is a device, pipe or socket, not a ";
  EXPECT_EQ(error_of([] { recoil::pipeline::load_sweep("/dev/zero"); }), device + "sweep file (a regular file)");
  EXPECT_EQ(error_of([&] { recoil::pipeline::load_robustness_suite(dir / "pipe.toml"); }),
            dir / "pipe.toml" + ": is a device, pipe or socket, not a robustness suite (a regular file)");
  // --policy NAME=FILE: a folder (a regression: it was a raw basic_filebuf error) and a device.
  EXPECT_EQ(error_of([&] { recoil::pipeline::parse_policy_choice("a=" + dir / "folder.toml"); }),
            "--policy a=" + dir / "folder.toml" + ": " + dir / "folder.toml" + ": is a folder, not a policy file");
  fs::create_directories(dir / "policy_folder");
  EXPECT_EQ(error_of([&] { recoil::pipeline::parse_policy_choice("a=" + dir / "policy_folder"); }),
            "--policy a=" + dir / "policy_folder" + ": " + dir / "policy_folder" + ": is a folder, not a policy file");
  EXPECT_EQ(error_of([] { recoil::pipeline::parse_policy_choice("a=/dev/zero"); }),
            "--policy a=/dev/zero: " + device + "policy file (a regular file)");
  // A sweep folder whose jobs.csv is a pipe; a run folder whose timeseries.csv is one.
  fs::create_directories(dir / "sweep");
  ASSERT_EQ(::mkfifo((dir / "sweep/jobs.csv").c_str(), 0600), 0);
  EXPECT_EQ(error_of([&] { recoil::pipeline::collect_sweep_results(dir / "sweep"); }),
            dir / "sweep/jobs.csv" + ": is a device, pipe or socket, not a sweep job list (a regular file)");
  fs::create_directories(dir / "run");
  ASSERT_EQ(::mkfifo((dir / "run/timeseries.csv").c_str(), 0600), 0);
  EXPECT_EQ(error_of([&] { recoil::read_run_folder(dir / "run"); }),
            dir / "run/timeseries.csv" + ": is a device, pipe or socket, not a timeseries table (a regular file)");
}

TEST(ReplayInput, ARegularFileIsNotARunFolderAndNotMissing) {
  ScratchDir dir("replay");
  recoil::test::write_file(dir / "timeseries.csv", "x\n");
  EXPECT_EQ(error_of([&] { recoil::read_run_folder(dir / "timeseries.csv"); }),
            dir / "timeseries.csv" +
                ": is a file, not a run folder (give the folder written by `recoil eval`, `run` or `rollout`)");
  EXPECT_EQ(error_of([&] { recoil::read_run_folder(dir / "absent"); }), dir / "absent" + ": no such folder");
}

TEST(OutputFolders, AFileInTheWayOrAFolderThatCannotBeMadeIsSaidBeforeTheWork) {
  ScratchDir dir("out");
  recoil::test::write_file(dir / "file", "x\n");
  EXPECT_EQ(error_of([&] { recoil::check_output_folder(dir / "file"); }),
            dir / "file" + ": exists and is not a folder (give a folder to write into)");
  EXPECT_EQ(error_of([&] { recoil::check_output_folder(dir / "file/sub/run"); }),
            dir / "file/sub/run" + ": cannot create the folder: " + dir / "file" + " is a file");
  // /proc takes no folders: that is not a lack of disk space.
  EXPECT_EQ(error_of([] { recoil::check_output_folder("/proc/forbidden"); }),
            "/proc/forbidden: cannot create the folder: /proc takes no new folders");
  EXPECT_EQ(recoil::free_bytes_at("/proc/forbidden"), UINT64_MAX);  // unknown, not 0
  // A folder that can be made is fine, and is not made by the check.
  EXPECT_EQ(error_of([&] { recoil::check_output_folder(dir / "new/deeper"); }), "accepted");
  EXPECT_FALSE(fs::exists(dir / "new"));
  EXPECT_EQ(error_of([&] { recoil::check_output_folder(dir.str()); }), "accepted");
}

TEST(OutputFolders, SizesAreInTheirOwnUnitsAndTheShortfallReadsAsTwoDifferentNumbers) {
  EXPECT_EQ(recoil::byte_size_text(0), "0 B");
  EXPECT_EQ(recoil::byte_size_text(950), "950 B");
  EXPECT_EQ(recoil::byte_size_text(999'499), "999 kB");
  EXPECT_EQ(recoil::byte_size_text(999'500), "1 MB");
  EXPECT_EQ(recoil::byte_size_text(41'200'000), "41.2 MB");
  EXPECT_EQ(recoil::byte_size_text(3'050'000'000), "3.05 GB");
  EXPECT_EQ(recoil::byte_size_text(41'943'040'000'000), "41.9 TB");
  // A nearly full disk: once "about 0.0 GB, but only 0.0 GB are free".
  EXPECT_EQ(recoil::shortfall_text(40'000'000, 12'300'000), "about 40 MB, but only 12.3 MB are free");
  EXPECT_EQ(recoil::shortfall_text(4'000, 0), "about 4 kB, but only 0 B are free");
  // Rounded alike: the exact byte counts.
  EXPECT_EQ(recoil::shortfall_text(1'234'600'000, 1'234'000'000),
            "about 1234600000 bytes, but only 1234000000 bytes are free");
}

TEST(InputFiles, ASweepASuiteAndAScenarioThatAreNotTomlSayItAlikeAtFileLineAndColumn) {
  // Line 2, column 8: the second '=' of "name = = 1".
  const std::string text = "[x]\nname = = 1\n";
  const std::string sweep = error_of([&] { recoil::pipeline::parse_sweep(text, "bad.toml"); });
  EXPECT_EQ(sweep.rfind("bad.toml:2:8: malformed TOML: ", 0), 0u) << sweep;
  EXPECT_EQ(error_of([&] { recoil::pipeline::parse_robustness_suite(text, "bad.toml"); }), sweep);
  EXPECT_EQ(error_of([&] { recoil::parse_scenario(text, "bad.toml"); }), sweep);
  EXPECT_EQ(error_of([&] { recoil::parse_toml_document(text, "bad.toml"); }), sweep);
}

TEST(CsvCells, EveryCommaEndsACellAndAnEmptyLastCellIsKept) {
  using recoil::csv_cells;
  EXPECT_EQ(csv_cells(""), std::vector<std::string>{});
  EXPECT_EQ(csv_cells("a"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(csv_cells("a,b"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(csv_cells("a,,b,"), (std::vector<std::string>{"a", "", "b", ""}));
  EXPECT_EQ(csv_cells(","), (std::vector<std::string>{"", ""}));
}

}  // namespace
