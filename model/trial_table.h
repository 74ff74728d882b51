// (CSV or OpenSim storage file of a measured trial) => named columns of numbers
//
// The measured trials (e.g. the Grand Challenge files in shared/data: kinematics_right_leg.csv,
// goniometer.csv, knee_forces.csv) are comma-separated tables with one header row of column
// names and one row of numbers per sample, the first column usually time_s. OpenSim storage
// files (.sto, .mot; e.g. the DM fluoroscopy) have header lines up to a line "endheader", then
// the same kind of table with cells separated by tabs or spaces; a header's nRows= and
// nColumns=, when present, must match the table. A file is read as storage when its extension
// is .sto or .mot or when a line "endheader" comes before any line with a comma. Problems are
// ConfigErrors that name the file, the row or column and the rule: a file that cannot be read,
// a row of the wrong length, a cell that is not a number, a missing column (listing the ones
// present), a time column that does not strictly increase.
#pragma once

#include <string>
#include <vector>

namespace genu {

struct TrialTable {
  std::string path;
  std::vector<std::string> names;            // header, in file order
  std::vector<std::vector<double>> columns;  // columns[j][row]

  int rows() const { return columns.empty() ? 0 : static_cast<int>(columns[0].size()); }
  bool HasColumn(const std::string& name) const;
  // The column; a missing one is a ConfigError naming what asked for it (e.g. the config key)
  // and listing the columns present.
  const std::vector<double>& Column(const std::string& name, const std::string& wanted_by) const;
  // The column, checked to increase strictly (a time axis); the error names the first data
  // row (counted from 1) that does not.
  const std::vector<double>& TimeColumn(const std::string& name,
                                        const std::string& wanted_by) const;
};

// Blank cells: an error (kinematics, forces), or missing samples read as NaN (markers that
// were not seen, a plate's CoP out of contact).
enum class BlankCells { kError, kMissing };

TrialTable ReadTrialTable(const std::string& path, BlankCells blank = BlankCells::kError);
// Whether text (read from path) is an OpenSim storage file rather than a CSV.
bool IsStorageText(const std::string& text, const std::string& path);
// The same from text already in memory; path only names it in errors.
TrialTable ParseTrialTable(const std::string& text, const std::string& path,
                           BlankCells blank = BlankCells::kError);

}  // namespace genu
