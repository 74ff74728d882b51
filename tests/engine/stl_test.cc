#include "model/stl.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

namespace genu {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("genu_stl_" + name)).string();
}

std::string WriteText(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// A unit right triangle in z = 0 and a second one making a 1 x 1 square.
TriangleMesh Square() {
  TriangleMesh m;
  m.corners = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  return m;
}

std::string ErrorOf(const std::string& path, double scale = 1.0) {
  try {
    ReadStl(path, scale);
  } catch (const StlError& e) {
    return e.what();
  }
  return "";
}

const char* kAsciiSquare =
    "solid square made by hand\n"
    "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
    "      vertex 1 1 0\n    endloop\n  endfacet\n"
    "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 1 0\n"
    "      vertex 0 1 0\n    endloop\n  endfacet\n"
    "endsolid square\n";

TEST(Stl, BinaryRoundTripKeepsVerticesAndArea) {
  const std::string path = TempPath("square.stl");
  WriteBinaryStl(path, Square());
  EXPECT_EQ(std::filesystem::file_size(path), 84u + 50u * 2u);
  const TriangleMesh m = ReadStl(path);
  ASSERT_EQ(m.num_triangles(), 2);
  EXPECT_EQ(m.corner(1, 2), Eigen::Vector3d(0, 1, 0));
  EXPECT_DOUBLE_EQ(m.TotalArea(), 1.0);
  EXPECT_DOUBLE_EQ(m.AreaVector(0).z(), 0.5);  // counter-clockwise seen from +z
}

TEST(Stl, AsciiAndBinaryReadAlikeInMillimetres) {
  const TriangleMesh a = ReadStl(WriteText("square_ascii.stl", kAsciiSquare), MetresPerUnit("mm"));
  ASSERT_EQ(a.num_triangles(), 2);
  EXPECT_DOUBLE_EQ(a.TotalArea(), 1e-6);  // 1 mm^2
  EXPECT_DOUBLE_EQ(a.corner(0, 1).x(), 1e-3);
}

TEST(Stl, BinaryWhoseHeaderStartsWithSolidIsStillBinary) {
  const std::string path = TempPath("solid_header.stl");
  WriteBinaryStl(path, Square());
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.write("solid exported", 14);
  f.close();
  EXPECT_EQ(ReadStl(path).num_triangles(), 2);
}

TEST(Stl, UnitsAreNamedOrRefused) {
  EXPECT_DOUBLE_EQ(MetresPerUnit("in"), 0.0254);
  EXPECT_DOUBLE_EQ(MetresPerUnit("cm"), 0.01);
  EXPECT_THROW(MetresPerUnit("feet"), std::invalid_argument);
}

TEST(Stl, MissingFileIsNamed) {
  EXPECT_NE(ErrorOf("/nonexistent/femur.stl").find("/nonexistent/femur.stl: cannot read"),
            std::string::npos);
}

TEST(Stl, EmptyFileIsRefused) {
  EXPECT_NE(ErrorOf(WriteText("empty.stl", "")).find("empty"), std::string::npos);
}

TEST(Stl, TruncatedBinaryStatesTheExpectedSize) {
  const std::string path = TempPath("truncated.stl");
  WriteBinaryStl(path, Square());
  std::filesystem::resize_file(path, 84 + 50 + 20);
  const std::string e = ErrorOf(path);
  EXPECT_NE(e.find("154 bytes, but 84 + 50 n = 184 for its n = 2"), std::string::npos) << e;
  std::filesystem::resize_file(path, 40);
  EXPECT_NE(ErrorOf(path).find("shorter than the 84-byte header"), std::string::npos);
}

TEST(Stl, AsciiSyntaxErrorNamesTheLine) {
  std::string text = kAsciiSquare;
  text.replace(text.find("endloop"), 7, "endlop");
  const std::string e = ErrorOf(WriteText("syntax.stl", text));
  EXPECT_NE(e.find("line 7: ASCII STL syntax error: expected 'endloop', got 'endlop'"),
            std::string::npos)
      << e;
  std::string unfinished = kAsciiSquare;
  unfinished.resize(unfinished.find("endsolid"));
  EXPECT_NE(ErrorOf(WriteText("unfinished.stl", unfinished)).find("the end of the file"),
            std::string::npos);
  std::string letters = kAsciiSquare;
  letters.replace(letters.find("vertex 1 0 0"), 12, "vertex 1 x 0");
  EXPECT_NE(ErrorOf(WriteText("letters.stl", letters)).find("expected a number, got 'x'"),
            std::string::npos);
}

TEST(Stl, NonFiniteVertexIsRefused) {
  TriangleMesh m = Square();
  m.corners[4].y() = std::numeric_limits<double>::quiet_NaN();
  const std::string path = TempPath("nan.stl");
  WriteBinaryStl(path, m);
  EXPECT_NE(ErrorOf(path).find("triangle 1 vertex 1 is not finite"), std::string::npos);
  std::string text = kAsciiSquare;
  text.replace(text.find("vertex 1 1 0"), 12, "vertex 1 inf 0");
  EXPECT_NE(ErrorOf(WriteText("inf.stl", text)).find("line 6: triangle 0 vertex 2 is not finite"),
            std::string::npos)
      << ErrorOf(WriteText("inf.stl", text));
}

TEST(Stl, ZeroAreaAndNoTrianglesAreRefused) {
  TriangleMesh degenerate;
  degenerate.corners = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  const std::string path = TempPath("degenerate.stl");
  WriteBinaryStl(path, degenerate);
  EXPECT_NE(ErrorOf(path).find("total area is zero"), std::string::npos);
  WriteBinaryStl(path, TriangleMesh{});
  EXPECT_NE(ErrorOf(path).find("holds no triangles"), std::string::npos);
  EXPECT_NE(ErrorOf(WriteText("none.stl", "solid x\nendsolid x\n")).find("holds no triangles"),
            std::string::npos);
}

}  // namespace
}  // namespace genu
