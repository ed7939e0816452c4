// The repository stands on its own: no file points at notes outside it (a clone has only the
// repository), and every document the README names exists.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Repository, NoFilePointsAtNotesOutsideIt) {
  const fs::path root = QUIETSTEP_SOURCE_DIR;
  const std::string outside = std::string("shared") + "/reference";  // not spelled out: this file would match
  int files = 0;
  for (const char* folder : {"src", "apps", "tests", "bench", "tools", "docs", "config", "models", "scripts", "cmake"}) {
    for (const auto& entry : fs::recursive_directory_iterator(root / folder)) {
      if (!entry.is_regular_file() || entry.path().extension() == ".png") continue;
      ++files;
      EXPECT_EQ(read(entry.path()).find(outside), std::string::npos) << entry.path();
    }
  }
  for (const char* file : {"README.md", "CMakeLists.txt", "Makefile"})
    EXPECT_EQ(read(root / file).find(outside), std::string::npos) << file;
  EXPECT_GT(files, 200);
}

TEST(Repository, TheDocumentsTheReadmeNamesExist) {
  const fs::path root = QUIETSTEP_SOURCE_DIR;
  for (const char* doc : {"docs/architecture.md", "docs/conventions.md", "docs/experiments.md", "docs/hardware.md",
                          "docs/simulation-realism.md", "docs/references.md"})
    EXPECT_TRUE(fs::exists(root / doc)) << doc;
}

}  // namespace
