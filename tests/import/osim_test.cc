// The OpenSim import (import/osim.cc): bad input gets a message naming the file, the element,
// the value and the rule. The import of a whole model: tests/import/osim_dm_test.cc.
#include "import/osim.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace genu {
namespace {

namespace fs = std::filesystem;

// Small inline models for the errors.
std::string WriteModel(const std::string& name, const std::string& text) {
  const fs::path p = fs::path(testing::TempDir()) / (name + std::to_string(getpid()) + ".osim");
  std::ofstream(p) << text;
  return p.string();
}

std::string ImportError(const std::string& path) {
  try {
    ImportOsim(path);
  } catch (const OsimError& e) {
    return e.what();
  }
  return "";
}

TEST(OsimImport, MissingFileNamesIt) {
  const std::string e = ImportError("/nonexistent/knee.osim");
  EXPECT_NE(e.find("/nonexistent/knee.osim: no such file"), std::string::npos) << e;
}

TEST(OsimImport, MalformedXmlNamesTheFile) {
  const std::string path = WriteModel("malformed", "<OpenSimDocument><Model name=\"x\">");
  const std::string e = ImportError(path);
  EXPECT_NE(e.find(path + ": malformed XML"), std::string::npos) << e;
}

TEST(OsimImport, MissingKneeBodyListsTheBodies) {
  const std::string path = WriteModel(
      "nofemur",
      "<OpenSimDocument Version=\"40000\"><Model name=\"m\"><BodySet name=\"bodyset\"><objects>"
      "<Body name=\"pelvis\"><mass>10</mass><mass_center>0 0 0</mass_center>"
      "<inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet>"
      "<JointSet name=\"jointset\"><objects /></JointSet></Model></OpenSimDocument>");
  const std::string e = ImportError(path);
  EXPECT_NE(e.find("no body \"femur_r\" (bodies: pelvis)"), std::string::npos) << e;
}

TEST(OsimImport, BadNumberNamesTheElement) {
  const std::string path = WriteModel(
      "badmass",
      "<OpenSimDocument Version=\"40000\"><Model name=\"m\"><BodySet name=\"bodyset\"><objects>"
      "<Body name=\"femur_r\"><mass>heavy</mass><mass_center>0 0 0</mass_center>"
      "<inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet></Model></OpenSimDocument>");
  const std::string e = ImportError(path);
  EXPECT_NE(e.find("<Body name=\"femur_r\">/<mass>: \"heavy\": not a list of finite numbers"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace genu
