// AtomicFile: the file appears whole at commit() and not before; an uncommitted or failed one leaves
// nothing behind; errors name the file. (A full disk: tests/cli's file-size-limit test.)
#include "quietstep/common/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace quietstep {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / "quietstep_atomic_file_test";
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_F(AtomicFileTest, TheFileAppearsWholeAtCommit) {
  AtomicFile file(path("out.csv"), "the table");
  file.stream() << "a,b\n1,2\n";
  EXPECT_FALSE(fs::exists(path("out.csv")));  // only the .tmp so far
  EXPECT_TRUE(fs::exists(path("out.csv.tmp")));
  file.commit();
  EXPECT_EQ(read(path("out.csv")), "a,b\n1,2\n");
  EXPECT_FALSE(fs::exists(path("out.csv.tmp")));
}

TEST_F(AtomicFileTest, CommitReplacesAnOlderFile) {
  std::ofstream(path("out.csv")) << "old\n";
  AtomicFile file(path("out.csv"), "the table");
  file.stream() << "new\n";
  EXPECT_EQ(read(path("out.csv")), "old\n");  // untouched until the new one is whole
  file.commit();
  EXPECT_EQ(read(path("out.csv")), "new\n");
}

TEST_F(AtomicFileTest, AFileNeverCommittedLeavesNothing) {
  {
    AtomicFile file(path("out.csv"), "the table");
    file.stream() << "half a row";
  }  // e.g. an exception on the way
  EXPECT_FALSE(fs::exists(path("out.csv")));
  EXPECT_FALSE(fs::exists(path("out.csv.tmp")));
}

TEST_F(AtomicFileTest, ErrorsNameTheFile) {
  const std::string missing = path("no/such/dir/out.csv");
  try {
    AtomicFile file(missing, "the table");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the table"));
    EXPECT_THAT(e.what(), HasSubstr(missing));
  }
  // A failed write (the stream in a failed state) is reported by check() and commit(), and removes
  // the .tmp.
  AtomicFile file(path("out.csv"), "the table");
  file.stream().setstate(std::ios::badbit);
  try {
    file.check();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("writing the table '" + path("out.csv") + "' failed"));
  }
  EXPECT_FALSE(fs::exists(path("out.csv.tmp")));
  EXPECT_FALSE(fs::exists(path("out.csv")));
}

}  // namespace
}  // namespace quietstep
