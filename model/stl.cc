#include "model/stl.h"

#include <Eigen/Geometry>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace genu {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw StlError(path + ": " + what);
}

float ReadFloat(const char* p) {
  std::uint32_t bits = static_cast<std::uint8_t>(p[0]) |
                       static_cast<std::uint32_t>(static_cast<std::uint8_t>(p[1])) << 8 |
                       static_cast<std::uint32_t>(static_cast<std::uint8_t>(p[2])) << 16 |
                       static_cast<std::uint32_t>(static_cast<std::uint8_t>(p[3])) << 24;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::uint32_t ReadCount(const std::string& bytes) {
  std::uint32_t n = 0;
  for (int k = 3; k >= 0; --k) n = n << 8 | static_cast<std::uint8_t>(bytes[80 + k]);
  return n;
}

void ParseBinary(const std::string& path, const std::string& bytes, double scale,
                 TriangleMesh& mesh) {
  const std::uint32_t n = ReadCount(bytes);
  mesh.corners.reserve(3 * static_cast<size_t>(n));
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* record = bytes.data() + 84 + 50 * static_cast<size_t>(t);
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d v;
      for (int j = 0; j < 3; ++j) v[j] = ReadFloat(record + 12 + 12 * k + 4 * j);
      if (!v.allFinite()) {
        Fail(path,
             "triangle " + std::to_string(t) + " vertex " + std::to_string(k) + " is not finite");
      }
      mesh.corners.push_back(v * scale);
    }
  }
}

// A whitespace tokenizer that knows the line of each token.
class Tokens {
 public:
  Tokens(const std::string& path, const std::string& text) : path_(path), text_(text) {}
  bool Done() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  std::string Next() {
    SkipSpace();
    const size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  // The rest of the current line (the solid's name).
  void SkipLine() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  void Expect(const char* word) {
    const int line = this->line();
    const std::string got = Next();
    if (got != word) {
      Error(line, std::string("expected '") + word + "', got " +
                      (got.empty() ? std::string("the end of the file") : "'" + got + "'"));
    }
  }
  double Number() {
    const int line = this->line();
    const std::string s = Next();
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0') {
      Error(line, "expected a number, got " +
                      (s.empty() ? std::string("the end of the file") : "'" + s + "'"));
    }
    return v;
  }
  [[noreturn]] void Error(int line, const std::string& what) const {
    Fail(path_, "line " + std::to_string(line) + ": ASCII STL syntax error: " + what);
  }
  int line() {
    SkipSpace();
    return line_;
  }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  const std::string& path_;
  const std::string& text_;
  size_t pos_ = 0;
  int line_ = 1;
};

void ParseAscii(const std::string& path, const std::string& text, double scale,
                TriangleMesh& mesh) {
  Tokens tokens(path, text);
  tokens.Expect("solid");
  tokens.SkipLine();
  int t = 0;
  for (;;) {
    const int line = tokens.line();
    const std::string word = tokens.Next();
    if (word == "endsolid") break;
    if (word != "facet") {
      tokens.Error(line,
                   "expected 'facet' or 'endsolid', got " +
                       (word.empty() ? std::string("the end of the file") : "'" + word + "'"));
    }
    tokens.Expect("normal");
    for (int j = 0; j < 3; ++j) tokens.Number();
    tokens.Expect("outer");
    tokens.Expect("loop");
    for (int k = 0; k < 3; ++k) {
      tokens.Expect("vertex");
      const int vertex_line = tokens.line();
      Eigen::Vector3d v;
      for (int j = 0; j < 3; ++j) v[j] = tokens.Number();
      if (!v.allFinite()) {
        Fail(path, "line " + std::to_string(vertex_line) + ": triangle " + std::to_string(t) +
                       " vertex " + std::to_string(k) + " is not finite");
      }
      mesh.corners.push_back(v * scale);
    }
    tokens.Expect("endloop");
    tokens.Expect("endfacet");
    ++t;
  }
}

}  // namespace

Eigen::Vector3d TriangleMesh::AreaVector(int t) const {
  return 0.5 * (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
}

double TriangleMesh::TotalArea() const {
  double area = 0.0;
  for (int t = 0; t < num_triangles(); ++t) area += Area(t);
  return area;
}

double MetresPerUnit(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 1e-2;
  if (unit == "mm") return 1e-3;
  if (unit == "in") return 0.0254;
  throw std::invalid_argument("unknown length unit \"" + unit + "\" (valid: m, cm, mm, in)");
}

TriangleMesh ReadStl(const std::string& path, double metres_per_unit) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot read the STL file (missing or unreadable)");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) Fail(path, "cannot read the STL file (read error)");
  if (bytes.empty()) Fail(path, "the STL file is empty");

  TriangleMesh mesh;
  const bool binary_size =
      bytes.size() >= 84 && bytes.size() == 84 + 50 * static_cast<size_t>(ReadCount(bytes));
  size_t first = bytes.find_first_not_of(" \t\r\n");
  const bool ascii_start = first != std::string::npos && bytes.compare(first, 5, "solid") == 0;
  if (binary_size) {
    ParseBinary(path, bytes, metres_per_unit, mesh);
  } else if (ascii_start) {
    ParseAscii(path, bytes, metres_per_unit, mesh);
  } else if (bytes.size() < 84) {
    Fail(path, "truncated binary STL: " + std::to_string(bytes.size()) +
                   " bytes, shorter than the 84-byte header and count");
  } else {
    const size_t n = ReadCount(bytes);
    Fail(path, "truncated or corrupt binary STL: " + std::to_string(bytes.size()) +
                   " bytes, but 84 + 50 n = " + std::to_string(84 + 50 * n) +
                   " for its n = " + std::to_string(n) + " triangles");
  }
  if (mesh.num_triangles() == 0) Fail(path, "the STL file holds no triangles");
  if (!(mesh.TotalArea() > 0.0)) Fail(path, "the triangles' total area is zero");
  return mesh;
}

void WriteBinaryStl(const std::string& path, const TriangleMesh& mesh) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw StlError(path + ": cannot write the STL file");
  char header[80] = "genu binary STL, metres";
  out.write(header, 80);
  auto put_u32 = [&out](std::uint32_t v) {
    char b[4] = {char(v & 0xff), char(v >> 8 & 0xff), char(v >> 16 & 0xff), char(v >> 24 & 0xff)};
    out.write(b, 4);
  };
  auto put_float = [&](double d) {
    const float f = static_cast<float>(d);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    put_u32(bits);
  };
  put_u32(static_cast<std::uint32_t>(mesh.num_triangles()));
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.AreaVector(t);
    const Eigen::Vector3d n = a.norm() > 0 ? Eigen::Vector3d(a.normalized()) : a;
    for (int j = 0; j < 3; ++j) put_float(n[j]);
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) put_float(mesh.corner(t, k)[j]);
    }
    out.write("\0\0", 2);
  }
  if (!out) throw StlError(path + ": cannot write the STL file");
}

}  // namespace genu
