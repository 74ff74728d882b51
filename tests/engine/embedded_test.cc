#include "model/embedded.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "infra/version.h"

namespace genu {
namespace {

TEST(Embedded, UnknownNameListsTheValidOnes) {
  try {
    EmbeddedFileText("data/no_such_file.toml");
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_file"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("valid names"), std::string::npos);
  }
}

TEST(Embedded, EveryFileHasTextAndALookupFindsIt) {
  for (const EmbeddedFile& f : EmbeddedFiles()) {
    EXPECT_FALSE(f.text.empty()) << f.name;
    EXPECT_EQ(EmbeddedFileText(f.name).data(), f.text.data());
  }
}

TEST(Version, ReportsVersionCommitAndDependencies) {
  EXPECT_STREQ(Version(), "0.1.0");
  EXPECT_GT(std::string(GitCommit()).size(), 0u);
  bool has_eigen = false;
  for (const auto& [name, version] : EngineDependencyVersions()) {
    if (name == "Eigen") has_eigen = version.rfind("3.4", 0) == 0;
  }
  EXPECT_TRUE(has_eigen);
}

}  // namespace
}  // namespace genu
