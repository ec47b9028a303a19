// The one child-process runner (recoil/pipeline/child_process.hpp): what it
// finds on the PATH, and a child's exit code and output.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "recoil/pipeline/child_process.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using recoil::test::ScratchDir;

// PATH set for the scope, as it was after.
class PathSetTo {
 public:
  explicit PathSetTo(const std::string& path) : old_(std::getenv("PATH") ? std::getenv("PATH") : "") {
    ::setenv("PATH", path.c_str(), 1);
  }
  ~PathSetTo() { ::setenv("PATH", old_.c_str(), 1); }

 private:
  std::string old_;
};

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(FindOnPath, FindsTheFirstExecutableOfThePathAndNothingElse) {
  ScratchDir dir("find_on_path");
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  std::ofstream(dir / "a/tool") << "not executable\n";
  std::ofstream(dir / "b/tool") << "#!/bin/sh\n";
  fs::permissions(dir / "b/tool", fs::perms::owner_all);
  fs::create_directories(dir / "c/tool");  // a folder is not a program
  PathSetTo path((dir / "c") + ":" + (dir / "a") + ":" + (dir / "b"));
  EXPECT_EQ(recoil::find_on_path("tool"), dir / "b/tool");
  EXPECT_EQ(recoil::find_on_path("absent_tool"), "");
  EXPECT_EQ(recoil::find_on_path(dir / "a/tool"), "");  // a path is taken as it is
  EXPECT_EQ(recoil::find_on_path(dir / "b/tool"), dir / "b/tool");
  EXPECT_EQ(recoil::find_on_path(""), "");
}

TEST(RunChild, GivesTheExitCodeAndAppendsBothStreamsToTheLog) {
  ScratchDir dir("run_child");
  const std::string log = dir / "log.txt";
  std::ofstream(log) << "before\n";
  const recoil::ChildResult r = recoil::run_child({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}, log);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.describe(), "exit 3");
  EXPECT_EQ(read_all(log), "before\nout\nerr\n");
  EXPECT_TRUE(recoil::run_child({"/bin/sh", "-c", "exit 0"}, log).ok());
  // A program that cannot be executed: the child's exit code 127, as a shell says.
  EXPECT_EQ(recoil::run_child({dir / "absent"}, log).exit_code, 127);
}

}  // namespace
