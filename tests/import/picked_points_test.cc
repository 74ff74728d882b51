#include "import/picked_points.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace genu {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("genu_pp_" + name);
  std::ofstream(path) << text;
  return path.string();
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadPickedPoints(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PickedPoints, ReadsActivePointsAndSkipsCommentedAndInactiveOnes) {
  const std::string path =
      WriteTemp("ok.pp",
                "<!DOCTYPE PickedPoints>\n<PickedPoints>\n"
                " <DocumentData><User name=\"x\"/></DocumentData>\n"
                " <point active=\"1\" name=\"aPCL\" x=\"0.5\" y=\"-1e-3\" "
                "z=\"2\"/>\n"
                " <!-- <point active=\"1\" name=\"old\" x=\"0\" y=\"0\" "
                "z=\"0\"/> -->\n"
                " <point active=\"0\" name=\"off\" x=\"0\" y=\"0\" z=\"0\"/>\n"
                " <point z=\"3\" name=\"pPCL\" y=\"4\" active=\"1\" x=\"5\"/>\n"
                "</PickedPoints>\n");
  const std::vector<PickedPoint> points = ReadPickedPoints(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].name, "aPCL");
  EXPECT_DOUBLE_EQ(points[0].p.y(), -1e-3);
  EXPECT_EQ(FindPickedPoint(points, "pPCL", path).p, Eigen::Vector3d(5, 4, 3));
}

TEST(PickedPoints, MissingFileIsNamed) {
  EXPECT_NE(ErrorOf("/nonexistent/a.pp").find("/nonexistent/a.pp: cannot read"), std::string::npos);
}

TEST(PickedPoints, MalformedXmlNamesTheLine) {
  const std::string path = WriteTemp("bad.pp", "<PickedPoints>\n<point name=\"a\" x=\"1\"\n");
  EXPECT_NE(ErrorOf(path).find(path + ":"), std::string::npos) << ErrorOf(path);
  EXPECT_NE(ErrorOf(path).find("malformed XML"), std::string::npos) << ErrorOf(path);
}

// A coordinate that is finite but no landmark of a knee (and that a run file written from it
// could not hold) is refused with the point, the axis and its value.
TEST(PickedPoints, ACoordinateFarOutsideAKneeIsRefused) {
  const std::string path = WriteTemp(
      "huge.pp",
      "<PickedPoints>\n<point name=\"aMCL\" x=\"1\" y=\"0\" z=\"1e300\"/>\n</PickedPoints>");
  const std::string e = ErrorOf(path);
  EXPECT_NE(e.find(path + ":2: point aMCL: z = 1e300: must lie within +-1e6"), std::string::npos)
      << e;
}

TEST(PickedPoints, NonNumericCoordinateNamesPointAndAxis) {
  const std::string path = WriteTemp(
      "nan.pp",
      "<PickedPoints>\n<point name=\"aMCL\" x=\"1\" y=\"abc\" z=\"0\"/>\n</PickedPoints>");
  const std::string e = ErrorOf(path);
  EXPECT_NE(e.find(path + ":2: point aMCL: attribute y"), std::string::npos) << e;
}

TEST(PickedPoints, DuplicateNamesAndUnknownLookupsAreRefused) {
  const std::string dup = WriteTemp("dup.pp",
                                    "<PickedPoints><point name=\"a\" x=\"1\" y=\"0\" z=\"0\"/>"
                                    "<point name=\"a\" x=\"2\" y=\"0\" z=\"0\"/></PickedPoints>");
  EXPECT_NE(ErrorOf(dup).find("used twice"), std::string::npos);
  const std::string one = WriteTemp("one.pp",
                                    "<PickedPoints><point name=\"a\" x=\"1\" y=\"0\" z=\"0\"/>"
                                    "</PickedPoints>");
  try {
    FindPickedPoint(ReadPickedPoints(one), "b", one);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no point named b (points: a)"), std::string::npos);
  }
}

}  // namespace
}  // namespace genu
