#include "model/trial_table.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "model/config.h"

namespace genu {
namespace {

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(Trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// Cells separated by runs of tabs and spaces (OpenSim storage files).
std::vector<std::string> SplitWhitespace(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (in >> cell) out.push_back(cell);
  return out;
}

bool HasStorageExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".sto" || ext == ".mot";
}

// A whole number after "key=" in a storage header line, or -1 when the line is not that key.
long HeaderCount(const std::string& line, const std::string& key, const std::string& path,
                 int row) {
  if (line.rfind(key + "=", 0) != 0) return -1;
  const std::string value = Trim(line.substr(key.size() + 1));
  char* end = nullptr;
  const long n = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != '\0' || n < 0) {
    throw ConfigError(path + ":" + std::to_string(row) + ": header " + key + " = \"" + value +
                      "\": must be a whole number >= 0");
  }
  return n;
}

}  // namespace

bool IsStorageText(const std::string& text, const std::string& path) {
  if (HasStorageExtension(path)) return true;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::string t = Trim(line);
    if (t == "endheader") return true;
    // A CSV's first line is its header of names: a comma before any endheader is a CSV.
    if (t.find(',') != std::string::npos) return false;
  }
  return false;
}

TrialTable ParseTrialTable(const std::string& text, const std::string& path, BlankCells blank) {
  TrialTable table;
  table.path = path;
  std::istringstream in(text);
  std::string line;
  int row = 0;
  bool have_header = false;
  const bool storage = IsStorageText(text, path);
  long storage_rows = -1, storage_columns = -1;
  if (storage) {
    // OpenSim storage: header lines (name, version, nRows=, nColumns=, inDegrees=, ...) up to
    // a line "endheader"; the table below has a row of names and cells split by whitespace.
    bool ended = false;
    while (!ended && std::getline(in, line)) {
      ++row;
      const std::string t = Trim(line);
      ended = t == "endheader";
      const long r = HeaderCount(t, "nRows", path, row);
      const long n = HeaderCount(t, "nColumns", path, row);
      if (r >= 0) storage_rows = r;
      if (n >= 0) storage_columns = n;
    }
    if (!ended) {
      throw ConfigError(path + ": an OpenSim storage file (.sto, .mot) needs its header to end " +
                        "with a line \"endheader\", and none was found in " + std::to_string(row) +
                        " lines");
    }
  }
  while (std::getline(in, line)) {
    ++row;
    if (Trim(line).empty()) continue;
    std::vector<std::string> cells = storage ? SplitWhitespace(line) : SplitCells(line);
    if (!have_header) {
      for (const std::string& name : cells) {
        if (name.empty()) {
          throw ConfigError(path + ":" + std::to_string(row) + ": empty column name in the header");
        }
      }
      table.names = cells;
      table.columns.assign(cells.size(), {});
      have_header = true;
      continue;
    }
    if (cells.size() != table.names.size()) {
      throw ConfigError(path + ":" + std::to_string(row) + ": " + std::to_string(cells.size()) +
                        " cells, the header has " + std::to_string(table.names.size()));
    }
    for (size_t j = 0; j < cells.size(); ++j) {
      if (cells[j].empty() && blank == BlankCells::kMissing) {
        table.columns[j].push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const char* begin = cells[j].c_str();
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(begin, &end);
      if (cells[j].empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
        throw ConfigError(path + ":" + std::to_string(row) + ": column " + table.names[j] +
                          " = \"" + cells[j] + "\": not a finite number");
      }
      table.columns[j].push_back(v);
    }
  }
  if (!have_header) {
    throw ConfigError(path + (storage ? ": no table after endheader" : ": empty file") +
                      " (expected a header row of names)");
  }
  if (storage_columns >= 0 && storage_columns != static_cast<long>(table.names.size())) {
    throw ConfigError(path + ": header nColumns = " + std::to_string(storage_columns) +
                      ", but the table has " + std::to_string(table.names.size()) + " columns");
  }
  if (storage_rows >= 0 && storage_rows != table.rows()) {
    throw ConfigError(path + ": header nRows = " + std::to_string(storage_rows) +
                      ", but the table has " + std::to_string(table.rows()) + " data rows");
  }
  if (table.rows() < 2) {
    throw ConfigError(path + ": " + std::to_string(table.rows()) +
                      " data rows; a trial needs at least 2");
  }
  return table;
}

TrialTable ReadTrialTable(const std::string& path, BlankCells blank) {
  std::ifstream in(path);
  if (!in) {
    throw ConfigError(path + ": cannot read the trial table (" + std::strerror(errno) + ")");
  }
  std::stringstream text;
  text << in.rdbuf();
  return ParseTrialTable(text.str(), path, blank);
}

bool TrialTable::HasColumn(const std::string& name) const {
  for (const std::string& n : names) {
    if (n == name) return true;
  }
  return false;
}

const std::vector<double>& TrialTable::Column(const std::string& name,
                                              const std::string& wanted_by) const {
  for (size_t j = 0; j < names.size(); ++j) {
    if (names[j] == name) return columns[j];
  }
  std::string present;
  for (const std::string& n : names) present += (present.empty() ? "" : ", ") + n;
  throw ConfigError(path + ": no column \"" + name + "\" (asked for by " + wanted_by +
                    "; columns present: " + present + ")");
}

const std::vector<double>& TrialTable::TimeColumn(const std::string& name,
                                                  const std::string& wanted_by) const {
  const std::vector<double>& t = Column(name, wanted_by);
  for (size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      std::ostringstream msg;
      msg.precision(10);
      // Data row i + 1 follows the header: file row i + 2 (blank lines aside).
      msg << path << ": column " << name << " must increase strictly, but data row " << i + 1
          << " has " << t[i] << " after " << t[i - 1];
      throw ConfigError(msg.str());
    }
  }
  return t;
}

}  // namespace genu
