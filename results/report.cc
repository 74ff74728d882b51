#include "results/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace genu {
namespace {

namespace fs = std::filesystem;

void WriteCsv(const RunRecord& run, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  for (size_t c = 0; c < run.channels.size(); ++c) {
    out << (c ? "," : "") << run.channels[c].name;
  }
  out << "\n";
  const size_t n = run.channels.empty() ? 0 : run.channels[0].values.size();
  char buf[32];
  for (size_t i = 0; i < n; ++i) {
    for (size_t c = 0; c < run.channels.size(); ++c) {
      std::snprintf(buf, sizeof buf, "%.9g", run.channels[c].values[i]);
      out << (c ? "," : "") << buf;
    }
    out << "\n";
  }
}

int ColumnOf(const RunRecord& run, const std::string& channel) {
  for (size_t c = 0; c < run.channels.size(); ++c) {
    if (run.channels[c].name == channel) return static_cast<int>(c) + 1;  // gnuplot counts from 1
  }
  return 0;
}

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

ReportX ChooseReportX(const std::vector<RunRecord>& runs, ReportX requested) {
  if (requested != ReportX::kAuto) return requested;
  constexpr double kTurnBackDeg = 0.5;
  for (const RunRecord& run : runs) {
    const Channel* f = run.Find("flexion_deg");
    if (!f || f->values.empty()) continue;
    // Monotone either way: the largest retreat from the running maximum, and from the minimum.
    double hi = f->values.front(), lo = hi, down = 0.0, up = 0.0;
    for (double v : f->values) {
      if (!std::isfinite(v)) continue;
      hi = std::max(hi, v);
      lo = std::min(lo, v);
      down = std::max(down, hi - v);
      up = std::max(up, v - lo);
    }
    if (std::min(down, up) > kTurnBackDeg) return ReportX::kActivityPct;
  }
  return ReportX::kFlexion;
}

std::vector<ReportPlot> StandardPlots(const RunRecord& run, ReportX x) {
  const std::string X = x == ReportX::kActivityPct ? "activity_pct" : "flexion_deg";
  std::vector<ReportPlot> plots = {
      {"condylar_ap",
       "Condylar AP translation of the femoral low points",
       X,
       {"lateral_ap_mm", "medial_ap_mm"},
       "AP position on the tray (mm, + anterior)"},
      {"axial_rotation",
       "Axial rotation",
       X,
       {"axial_rotation_deg"},
       "tibial internal rotation (deg)"},
      {"tibiofemoral_force",
       "Tibiofemoral contact force",
       X,
       {"tf_lateral_force_N", "tf_medial_force_N", "tf_total_force_N"},
       "force (N)"},
      {"patellofemoral_force",
       "Patellofemoral contact force",
       X,
       {"patellofemoral_force_N"},
       "force (N)"},
      {"quadriceps_force", "Quadriceps force", X, {"quadriceps_force_N"}, "force (N)"},
      {"flexion_tracking",
       "Knee flexion against its desired profile",
       "activity_pct",
       {"flexion_deg", "flexion_desired_deg"},
       "flexion (deg)"},
  };
  ReportPlot ligaments{"ligament_forces", "Ligament bundle forces", X, {}, "force (N)"};
  for (const Channel& c : run.channels) {
    if (c.name.rfind("ligament_", 0) == 0 && c.name.size() > 8 &&
        c.name.compare(c.name.size() - 8, 8, "_force_N") == 0) {
      ligaments.y_channels.push_back(c.name);
    }
  }
  plots.push_back(ligaments);
  return plots;
}

void WriteReport(const std::vector<RunRecord>& runs, const std::vector<std::string>& labels,
                 const std::string& folder, ReportX x) {
  if (runs.empty()) throw std::runtime_error("no runs to report");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder)) {
    throw std::runtime_error("cannot create the report folder " + folder);
  }
  const fs::path dir(folder);
  std::vector<std::string> csv;
  for (size_t r = 0; r < runs.size(); ++r) {
    csv.push_back("channels_" + std::to_string(r) + ".csv");
    WriteCsv(runs[r], dir / csv.back());
  }

  // One gnuplot script draws every plot twice: PNG (pngcairo) and SVG.
  const std::vector<ReportPlot> plots = StandardPlots(runs[0], ChooseReportX(runs, x));
  // A plotted channel without one finite sample leaves gnuplot nothing to draw: name them.
  std::string empty;
  for (size_t r = 0; r < runs.size(); ++r) {
    if (runs[r].channels.empty())
      empty += (empty.empty() ? "" : ", ") + labels[r] + ": no channels";
    std::vector<std::string> seen;
    for (const ReportPlot& p : plots) {
      std::vector<std::string> used = p.y_channels;
      used.push_back(p.x_channel);
      for (const std::string& name : used) {
        const Channel* c = runs[r].Find(name);
        if (!c || std::find(seen.begin(), seen.end(), name) != seen.end()) continue;
        seen.push_back(name);
        if (std::none_of(c->values.begin(), c->values.end(),
                         [](double v) { return std::isfinite(v); })) {
          empty += (empty.empty() ? "" : ", ") + labels[r] + ": " + name;
        }
      }
    }
  }
  if (!empty.empty()) {
    throw std::runtime_error("nothing to plot in channels without a finite sample (" + empty + ")");
  }
  std::ofstream gp(dir / "plots.gp");
  gp << "# Generated by genu report; rerun with: gnuplot plots.gp\n"
     << "set datafile separator ','\nset key outside right top\nset grid\n";
  for (const char* format : {"png", "svg"}) {
    gp << (std::string(format) == "png"
               ? "set terminal pngcairo noenhanced size 1000,600 font 'Sans,11'\n"
               : "set terminal svg noenhanced size 1000,600 font 'Sans,11' background '#ffffff'\n");
    for (const ReportPlot& p : plots) {
      gp << "set output " << Quoted(p.file + "." + format) << "\n"
         << "set title " << Quoted(p.title) << "\nset xlabel " << Quoted(p.x_channel)
         << "\nset ylabel " << Quoted(p.y_label) << "\nplot ";
      bool first = true;
      for (size_t r = 0; r < runs.size(); ++r) {
        const int x = ColumnOf(runs[r], p.x_channel);
        for (const std::string& y : p.y_channels) {
          const int col = ColumnOf(runs[r], y);
          if (x == 0 || col == 0) continue;
          const std::string title = runs.size() > 1 ? labels[r] + ": " + y : y;
          gp << (first ? "" : ", \\\n     ") << Quoted(csv[r]) << " every ::1 using " << x << ":"
             << col << " with lines lw 2 title " << Quoted(title);
          first = false;
        }
      }
      if (first) gp << "NaN notitle";
      gp << "\n";
    }
  }
  gp << "set output\n";
  gp.close();
  const std::string command = "cd " + Quoted(dir.string()) + " && gnuplot plots.gp 2>gnuplot.log";
  if (std::system(command.c_str()) != 0) {
    throw std::runtime_error("gnuplot failed (is Debian's gnuplot-nox installed? see " +
                             (dir / "gnuplot.log").string() + ")");
  }

  // The index page.
  std::ofstream html(dir / "index.html");
  html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>genu report</title>"
       << "<style>body{font-family:sans-serif;max-width:1040px;margin:auto}img{width:100%}"
       << "td,th{padding:2px 8px;text-align:right}</style></head><body>\n<h1>genu report</h1>\n";
  html << "<table><tr><th>run</th><th>status</th><th>reason</th><th>configuration hash</th>"
       << "<th>channels (CSV)</th></tr>\n";
  for (size_t r = 0; r < runs.size(); ++r) {
    html << "<tr><td>" << labels[r] << "</td><td>" << runs[r].status << "</td><td>"
         << runs[r].reason << "</td><td>" << runs[r].config_hash << "</td><td><a href=\"" << csv[r]
         << "\">" << csv[r] << "</a></td></tr>\n";
  }
  html << "</table>\n<h2>Outcomes</h2>\n<table><tr><th>outcome</th>";
  for (const std::string& l : labels) html << "<th>" << l << "</th>";
  html << "<th>unit</th></tr>\n";
  for (size_t i = 0; i < runs[0].outcomes.size(); ++i) {
    html << "<tr><td style=\"text-align:left\">" << runs[0].outcomes[i].name << "</td>";
    for (const RunRecord& run : runs) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4g",
                    i < run.outcomes.size() ? run.outcomes[i].value : 0.0 / 0.0);
      html << "<td>" << buf << "</td>";
    }
    html << "<td>" << runs[0].outcomes[i].units << "</td></tr>\n";
  }
  html << "</table>\n";
  for (const ReportPlot& p : plots) {
    html << "<h2>" << p.title << "</h2>\n<img src=\"" << p.file << ".svg\" alt=\"" << p.title
         << "\"> <a href=\"" << p.file << ".png\">PNG</a>\n";
  }
  html << "</body></html>\n";
}

}  // namespace genu
