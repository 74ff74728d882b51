// An output is replaced whole or not at all, and only one writer holds it at a time.
#include "infra/durable.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace genu {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  const std::string p = (fs::temp_directory_path() / ("genu_durable_" + name)).string();
  fs::remove(p);
  fs::remove(p + ".tmp");
  return p;
}

std::string Contents(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

TEST(WriteDurably, ReplacesTheFileWithWhatWasWrittenAndVerified) {
  const std::string path = TempPath("replace.txt");
  WriteText(path, "old");
  bool verified = false;
  WriteDurably(
      path, [](const std::string& tmp) { WriteText(tmp, "new"); },
      [&](const std::string& tmp) { verified = Contents(tmp) == "new"; });
  EXPECT_TRUE(verified);
  EXPECT_EQ(Contents(path), "new");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  fs::remove(path);
}

TEST(WriteDurably, AFailedVerificationLeavesTheOldFileAndNoTemporary) {
  const std::string path = TempPath("verify.txt");
  WriteText(path, "old");
  try {
    WriteDurably(
        path, [](const std::string& tmp) { WriteText(tmp, "half"); },
        [](const std::string& tmp) { throw std::runtime_error(tmp + ": reads back wrong"); });
    FAIL() << "expected an error";
  } catch (const DiskFullError&) {
    FAIL() << "not a full disk";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reads back wrong"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Contents(path), "old");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  fs::remove(path);
}

TEST(WriteDurably, AnErrorNamingNoSpaceIsADiskFullError) {
  const std::string path = TempPath("full.txt");
  try {
    WriteDurably(
        path,
        [](const std::string& tmp) {
          WriteText(tmp, "x");
          throw std::runtime_error(tmp + ": cannot write (No space left on device)");
        },
        [](const std::string&) {});
    FAIL() << "expected an error";
  } catch (const DiskFullError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("no space left on device", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(OutputLock, ASecondWriterIsRefusedUntilTheFirstLetsGo) {
  const std::string path = TempPath("locked.h5");
  {
    const OutputLock first(path);
    try {
      const OutputLock second(path);
      FAIL() << "expected the second lock to be refused";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": another genu process is writing"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(OutputLock again(path));
  fs::remove(path + ".lock");
}

}  // namespace
}  // namespace genu
