#include "results/report.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace genu {
namespace {

namespace fs = std::filesystem;

// A run whose curves are known: flexion 0..120 deg, LAP = -0.1 * flexion, MAP = sin.
RunRecord SyntheticRun(double scale) {
  RunRecord r;
  r.name = "000000";
  r.status = "completed";
  const int n = 200;
  auto channel = [&](const std::string& name, const char* units, auto f) {
    Channel c{name, units, name, {}};
    for (int i = 0; i < n; ++i) c.values.push_back(f(120.0 * i / (n - 1)));
    r.channels.push_back(c);
  };
  channel("flexion_deg", "deg", [](double f) { return f; });
  channel("activity_pct", "%", [](double f) { return f / 1.2; });
  channel("flexion_desired_deg", "deg", [](double f) { return f + 0.5; });
  channel("lateral_ap_mm", "mm", [&](double f) { return -0.1 * scale * f; });
  channel("medial_ap_mm", "mm", [&](double f) { return scale * std::sin(f / 20.0); });
  channel("axial_rotation_deg", "deg", [&](double f) { return 0.1 * scale * f; });
  channel("tf_lateral_force_N", "N", [&](double f) { return 10.0 * scale * f; });
  channel("tf_medial_force_N", "N", [&](double f) { return 12.0 * scale * f; });
  channel("tf_total_force_N", "N", [&](double f) { return 22.0 * scale * f; });
  channel("patellofemoral_force_N", "N", [&](double f) { return 20.0 * scale * f; });
  channel("quadriceps_force_N", "N", [&](double f) { return 25.0 * scale * f; });
  channel("ligament_lcl_force_N", "N", [&](double f) { return 100.0 - f * scale * 0.5; });
  r.outcomes.push_back({"max_flexion_deg", 120.0, "deg", "maximum flexion"});
  return r;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The x-axis: flexion while every run's flexion is monotone (a bend, a chair rise), activity %
// once one turns back by more than 0.5 deg (squat to rise, a stance phase); --x overrides it.
TEST(Report, ChoosesActivityPercentWhenFlexionTurnsBack) {
  RunRecord bend = SyntheticRun(1.0);
  EXPECT_EQ(ChooseReportX({bend}, ReportX::kAuto), ReportX::kFlexion);
  RunRecord rise = bend;  // 120 -> 0: monotone the other way
  for (Channel& c : rise.channels) {
    if (c.name == "flexion_deg") std::reverse(c.values.begin(), c.values.end());
  }
  EXPECT_EQ(ChooseReportX({bend, rise}, ReportX::kAuto), ReportX::kFlexion);
  RunRecord squat = bend;  // down and back up
  for (Channel& c : squat.channels) {
    if (c.name != "flexion_deg") continue;
    const size_t n = c.values.size();
    for (size_t i = n / 2; i < n; ++i) c.values[i] = c.values[n - 1 - i];
  }
  EXPECT_EQ(ChooseReportX({bend, squat}, ReportX::kAuto), ReportX::kActivityPct);
  RunRecord jitter = bend;  // a 0.3 deg wobble is no turn
  for (Channel& c : jitter.channels) {
    if (c.name == "flexion_deg") c.values[100] -= 0.3 + (c.values[100] - c.values[99]);
  }
  EXPECT_EQ(ChooseReportX({jitter}, ReportX::kAuto), ReportX::kFlexion);
  EXPECT_EQ(ChooseReportX({squat}, ReportX::kFlexion), ReportX::kFlexion);
  EXPECT_EQ(ChooseReportX({bend}, ReportX::kActivityPct), ReportX::kActivityPct);
  for (const ReportPlot& p : StandardPlots(squat, ReportX::kActivityPct)) {
    EXPECT_EQ(p.x_channel, "activity_pct") << p.file;
  }
}

TEST(Report, WritesPlotsWithCurvesCsvAndIndex) {
  const fs::path dir = fs::temp_directory_path() / "genu_report_test";
  fs::remove_all(dir);
  WriteReport({SyntheticRun(1.0), SyntheticRun(2.0)}, {"a", "b"}, dir.string());
  for (const ReportPlot& p : StandardPlots(SyntheticRun(1.0))) {
    // PNG: signature, 1000 x 600 (IHDR), and far larger than a blank canvas would compress to.
    const std::string png = Read(dir / (p.file + ".png"));
    ASSERT_GT(png.size(), 24u) << p.file;
    EXPECT_EQ(png.substr(1, 3), "PNG") << p.file;
    auto be32 = [&](size_t at) {
      return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
             (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
    };
    EXPECT_EQ(be32(16), 1000u) << p.file;
    EXPECT_EQ(be32(20), 600u) << p.file;
    EXPECT_GT(png.size(), 15000u) << p.file << ": looks blank";
    // SVG: one polyline path per curve and run, each with many points, and the legend.
    const std::string svg = Read(dir / (p.file + ".svg"));
    size_t curves = 0;
    for (size_t at = svg.find("<path"); at != std::string::npos; at = svg.find("<path", at + 1)) {
      const size_t end = svg.find("/>", at);
      const std::string path = svg.substr(at, end - at);
      if (std::count(path.begin(), path.end(), 'L') > 100) ++curves;
    }
    EXPECT_GE(curves, 2 * p.y_channels.size()) << p.file;
    EXPECT_NE(svg.find("b: " + p.y_channels[0]), std::string::npos) << p.file;
  }
  const std::string csv = Read(dir / "channels_1.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "flexion_deg,activity_pct,flexion_desired_deg,lateral_ap_mm,medial_ap_mm,"
            "axial_rotation_deg,tf_lateral_force_N,tf_medial_force_N,tf_total_force_N,"
            "patellofemoral_force_N,quadriceps_force_N,ligament_lcl_force_N");
  const std::string html = Read(dir / "index.html");
  EXPECT_NE(html.find("condylar_ap.svg"), std::string::npos);
  EXPECT_NE(html.find("max_flexion_deg"), std::string::npos);
}

TEST(Report, UnwritableFolderIsNamed) {
  try {
    WriteReport({SyntheticRun(1.0)}, {"a"}, "/proc/genu_report");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/genu_report"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace genu
