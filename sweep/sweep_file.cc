#include "sweep/sweep_file.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "infra/h5.h"

namespace genu {
namespace {

using h5::Handle;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Handle VlenStringType() {
  Handle t(H5Tcopy(H5T_C_S1));
  H5Tset_size(t.id(), H5T_VARIABLE);
  H5Tset_cset(t.id(), H5T_CSET_UTF8);
  return t;
}

// A chunked, compressed dataset of `rows` x `cols` (cols 0: 1-D) with a fill value.
Handle CreateTable(hid_t parent, const std::string& name, hid_t type, hsize_t rows, hsize_t cols,
                   const void* fill) {
  const int rank = cols ? 2 : 1;
  const hsize_t dims[2] = {rows, cols};
  const hsize_t chunk_rows = std::max<hsize_t>(1, std::min<hsize_t>(rows, cols > 64 ? 16 : 256));
  const hsize_t chunk[2] = {chunk_rows, std::max<hsize_t>(cols, 1)};
  Handle space(H5Screate_simple(rank, dims, nullptr));
  Handle plist(H5Pcreate(H5P_DATASET_CREATE));
  if (rows > 0) {
    H5Pset_chunk(plist.id(), rank, chunk);
    H5Pset_deflate(plist.id(), 4);
  }
  if (fill) H5Pset_fill_value(plist.id(), type, fill);
  H5Pset_fill_time(plist.id(), H5D_FILL_TIME_ALLOC);
  return Handle(h5::Check(
      H5Dcreate2(parent, name.c_str(), type, space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT),
      parent, name, "create the dataset"));
}

void WriteStrings(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  Handle type = VlenStringType();
  Handle set = CreateTable(parent, name, type.id(), values.size(), 0, nullptr);
  std::vector<const char*> p;
  for (const std::string& s : values) p.push_back(s.c_str());
  if (!values.empty()) {
    h5::Check(H5Dwrite(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), parent, name,
              "write the dataset");
  }
}

// A 1-D dataset of variable-length strings.
std::vector<std::string> ReadStrings(hid_t parent, const std::string& name) {
  const std::vector<hsize_t> dims = h5::Shape(parent, name);
  if (dims.size() != 1) {
    h5::Fail(parent, name, "shape " + h5::ShapeText(dims) + ", expected one dimension (strings)");
  }
  Handle set = h5::OpenDataset(parent, name);
  Handle file_type(H5Dget_type(set.id()));
  if (H5Tget_class(file_type.id()) != H5T_STRING || H5Tis_variable_str(file_type.id()) <= 0) {
    h5::Fail(parent, name, "not variable-length strings");
  }
  Handle space(H5Dget_space(set.id()));
  const hsize_t n = dims[0];
  std::vector<char*> p(n, nullptr);
  Handle type = VlenStringType();
  if (n > 0) {
    h5::Check(H5Dread(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), parent, name,
              "read the dataset");
  }
  std::vector<std::string> out;
  for (char* s : p) out.emplace_back(s ? s : "");
  if (n > 0) H5Dvlen_reclaim(type.id(), space.id(), H5P_DEFAULT, p.data());
  return out;
}

// Moves the values of one row (row-major) of a 1-D or 2-D dataset: from data into the
// file when write, else from the file into data.
void TransferRow(hid_t set, hid_t type, hsize_t row, hsize_t cols, void* data, bool write) {
  Handle space(H5Dget_space(set));
  const hsize_t start[2] = {row, 0}, count[2] = {1, std::max<hsize_t>(cols, 1)};
  const std::string what = (write ? "write row " : "read row ") + std::to_string(row);
  h5::Check(H5Sselect_hyperslab(space.id(), H5S_SELECT_SET, start, nullptr, count, nullptr), set,
            "", "select " + what);
  Handle mem(H5Screate_simple(cols ? 2 : 1, count, nullptr));
  h5::Check(write ? H5Dwrite(set, type, mem.id(), space.id(), H5P_DEFAULT, data)
                  : H5Dread(set, type, mem.id(), space.id(), H5P_DEFAULT, data),
            set, "", what);
}
void WriteRow(hid_t set, hid_t type, hsize_t row, hsize_t cols, const void* data) {
  TransferRow(set, type, row, cols, const_cast<void*>(data), true);
}
void ReadRow(hid_t set, hid_t type, hsize_t row, hsize_t cols, void* data) {
  TransferRow(set, type, row, cols, data, false);
}

// A dataset of `rows` x `cols` numbers (cols 0: 1-D), its shape checked first, row-major.
std::vector<double> ReadTable(hid_t parent, const std::string& name, hsize_t rows, hsize_t cols,
                              const std::string& rule) {
  h5::RequireShape(parent, name,
                   cols ? std::vector<hsize_t>{rows, cols} : std::vector<hsize_t>{rows}, rule);
  Handle set = h5::OpenDataset(parent, name);
  std::vector<double> out(rows * std::max<hsize_t>(cols, 1));
  if (!out.empty()) {
    h5::Check(H5Dread(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
              parent, name, "read the dataset");
  }
  return out;
}

std::vector<std::vector<double>> Rows(const std::vector<double>& flat, hsize_t rows, hsize_t cols) {
  std::vector<std::vector<double>> out(rows);
  for (hsize_t i = 0; i < rows; ++i) {
    out[i].assign(flat.begin() + i * cols, flat.begin() + (i + 1) * cols);
  }
  return out;
}

std::vector<hsize_t> Dims(hsize_t rows, hsize_t cols) {
  return cols ? std::vector<hsize_t>{rows, cols} : std::vector<hsize_t>{rows};
}

// A sweep file opened with its schema and the shape of every dataset checked against the
// variant count (the rows of `factors`) and the name lists, so that no read goes past an end.
struct OpenedSweep {
  Handle file, group;
  hsize_t variants = 0, channel_points = 0;
  std::vector<std::string> factor_names, outcome_names, channel_names;
};

OpenedSweep OpenSweep(const std::string& path, h5::Mode mode) {
  OpenedSweep s;
  s.file = h5::OpenFile(path, mode);
  if (!h5::Exists(s.file.id(), "sweep")) {
    throw std::runtime_error(path + ": not a genu sweep file (no /sweep group)");
  }
  s.group = h5::OpenGroup(s.file.id(), "sweep", false);
  const hid_t g = s.group.id();
  h5::RequireStringAttribute(g, "schema", kSweepSchema);
  s.factor_names = ReadStrings(g, "factor_names");
  const std::vector<hsize_t> f = h5::Shape(g, "factors");
  s.variants = f.empty() ? 0 : f[0];
  const hsize_t n = s.variants;
  h5::RequireShape(g, "factors", Dims(n, s.factor_names.size()),
                   "a row per variant, a column per factor_names");
  for (const char* name : {"status_code", "status", "reason", "config_hash", "wall_time_s"}) {
    h5::RequireShape(g, name, {n}, "one per variant, as the rows of factors");
  }
  s.outcome_names = ReadStrings(g, "outcome_names");
  const hsize_t m = s.outcome_names.size();
  for (const char* name : {"outcome_units", "outcome_descriptions"}) {
    h5::RequireShape(g, name, {m}, "one per outcome_names");
  }
  h5::RequireShape(g, "outcomes", Dims(n, m), "a row per variant, a column per outcome_names");
  s.channel_names = ReadStrings(g, "channel_order");
  if (h5::Exists(g, "activity_pct_axis")) {
    const std::vector<hsize_t> axis = h5::Shape(g, "activity_pct_axis");
    if (axis.size() != 1 || axis[0] < 2) {
      h5::Fail(g, "activity_pct_axis",
               "shape " + h5::ShapeText(axis) + ", expected [p] with p >= 2 points");
    }
    s.channel_points = axis[0];
    Handle c = h5::OpenGroup(g, "channels", false);
    for (const std::string& name : s.channel_names) {
      h5::RequireShape(c.id(), name, {n, s.channel_points},
                       "a row per variant, a column per point of activity_pct_axis");
    }
  } else {
    s.channel_names.clear();  // outcomes only
  }
  return s;
}

void CheckVariant(const OpenedSweep& s, std::uint64_t index) {
  if (index >= s.variants) {
    h5::Fail(s.group.id(), "",
             "variant " + std::to_string(index) + " is out of range: the file holds " +
                 std::to_string(s.variants) + " variants");
  }
}

std::vector<int> ReadStatusCodes(const OpenedSweep& s) {
  std::vector<int> codes(s.variants);
  Handle set = h5::OpenDataset(s.group.id(), "status_code");
  if (!codes.empty()) {
    h5::Check(H5Dread(set.id(), H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, codes.data()),
              s.group.id(), "status_code", "read the dataset");
  }
  for (size_t i = 0; i < codes.size(); ++i) {
    if (codes[i] < kVariantPending || codes[i] > kVariantRefused) {
      h5::Fail(s.group.id(), "status_code",
               "variant " + std::to_string(i) + " has status code " + std::to_string(codes[i]) +
                   " (valid: -1 pending, 0 completed, 1 abnormal, 2 refused)");
    }
  }
  return codes;
}

}  // namespace

std::vector<std::string> SweepHeader::Labels(size_t j) const {
  std::vector<std::string> out;
  if (j >= factor_labels.size() || factor_labels[j].empty()) return out;
  std::istringstream lines(factor_labels[j]);
  for (std::string line; std::getline(lines, line);) out.push_back(line);
  return out;
}

std::string SweepHeader::FactorText(size_t i, size_t j) const {
  const double v = factors.at(i).at(j);
  const std::vector<std::string> labels = Labels(j);
  if (!labels.empty()) {
    const double index = std::round(v);
    if (index >= 0 && index < static_cast<double>(labels.size()) && index == v) {
      return labels[static_cast<size_t>(index)];
    }
  }
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

void CreateSweepFile(const std::string& path, const SweepHeader& h) {
  Handle file = h5::OpenFile(path, h5::Mode::kCreate);
  Handle g = h5::OpenGroup(file.id(), "sweep", true);
  h5::WriteStringAttribute(g.id(), "schema", kSweepSchema);
  h5::WriteStringAttribute(g.id(), "name", h.name);
  h5::WriteStringAttribute(g.id(), "description", h.description);
  h5::WriteStringAttribute(g.id(), "design", h.design);
  h5::WriteStringAttribute(g.id(), "spec_toml", h.spec_toml);
  h5::WriteStringAttribute(g.id(), "base_config_toml", h.base_config_toml);
  h5::WriteStringAttribute(g.id(), "identity", h.identity);
  h5::WriteStringAttribute(g.id(), "shard", h.shard);
  h5::WriteStringAttribute(g.id(), "provenance", h.provenance_text);
  const hsize_t n = h.factors.size(), k = h.factor_names.size();
  WriteStrings(g.id(), "factor_names", h.factor_names);
  if (h.factor_labels.size() > h.factor_names.size()) {
    throw std::logic_error("CreateSweepFile: more factor_labels than factors");
  }
  std::vector<std::string> labels = h.factor_labels;
  labels.resize(h.factor_names.size());  // the factors not named: numeric
  WriteStrings(g.id(), "factor_labels", labels);
  {
    Handle set = CreateTable(g.id(), "factors", H5T_NATIVE_DOUBLE, n, k, &kNaN);
    std::vector<double> flat;
    for (const auto& row : h.factors) flat.insert(flat.end(), row.begin(), row.end());
    if (!flat.empty()) {
      h5::Check(H5Dwrite(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data()),
                g.id(), "factors", "write the dataset");
    }
  }
  const int pending = kVariantPending;
  CreateTable(g.id(), "status_code", H5T_NATIVE_INT, n, 0, &pending);
  {
    Handle type = VlenStringType();
    CreateTable(g.id(), "status", type.id(), n, 0, nullptr);
    CreateTable(g.id(), "reason", type.id(), n, 0, nullptr);
    CreateTable(g.id(), "config_hash", type.id(), n, 0, nullptr);
  }
  CreateTable(g.id(), "wall_time_s", H5T_NATIVE_DOUBLE, n, 0, &kNaN);
  const RecordLayout& L = h.layout;
  CreateTable(g.id(), "outcomes", H5T_NATIVE_DOUBLE, n, L.outcome_names.size(), &kNaN);
  WriteStrings(g.id(), "outcome_names", L.outcome_names);
  WriteStrings(g.id(), "outcome_units", L.outcome_units);
  WriteStrings(g.id(), "outcome_descriptions", L.outcome_descriptions);
  WriteStrings(g.id(), "channel_order", L.channel_names);  // the order inside records
  if (L.channel_points > 0) {
    Handle c = h5::OpenGroup(g.id(), "channels", true);
    std::vector<double> axis(L.channel_points);
    for (int i = 0; i < L.channel_points; ++i) axis[i] = 100.0 * i / (L.channel_points - 1);
    h5::WriteChannel(g.id(), "activity_pct_axis", axis, "%",
                     "activity % of every point of the resampled channels");
    for (size_t j = 0; j < L.channel_names.size(); ++j) {
      Handle set =
          CreateTable(c.id(), L.channel_names[j], H5T_NATIVE_DOUBLE, n, L.channel_points, &kNaN);
      h5::WriteStringAttribute(set.id(), "units", L.channel_units[j]);
      h5::WriteStringAttribute(set.id(), "description", L.channel_descriptions[j]);
    }
  }
  h5::FlushFile(file.id());
}

bool IsSweepFile(const std::string& path) {
  try {
    Handle file = h5::OpenFile(path, h5::Mode::kReadOnly);
    return h5::Exists(file.id(), "sweep");
  } catch (const std::exception&) {
    return false;
  }
}

void WriteRecords(const std::string& path, const std::vector<VariantRecord>& records) {
  if (records.empty()) return;
  const OpenedSweep s = OpenSweep(path, h5::Mode::kReadWrite);
  const hid_t g = s.group.id();
  const hsize_t points = s.channel_points;
  std::vector<Handle> channel_sets;
  if (!s.channel_names.empty()) {
    Handle c = h5::OpenGroup(g, "channels", false);
    for (const std::string& name : s.channel_names) {
      channel_sets.push_back(h5::OpenDataset(c.id(), name));
    }
  }
  Handle code = h5::OpenDataset(g, "status_code");
  Handle status = h5::OpenDataset(g, "status");
  Handle reason = h5::OpenDataset(g, "reason");
  Handle hash = h5::OpenDataset(g, "config_hash");
  Handle wall = h5::OpenDataset(g, "wall_time_s");
  Handle outcomes = h5::OpenDataset(g, "outcomes");
  Handle str = VlenStringType();
  for (const VariantRecord& r : records) {
    CheckVariant(s, r.index);
    if (r.outcomes.size() != s.outcome_names.size()) {
      throw std::runtime_error("sweep record " + std::to_string(r.index) + ": " +
                               std::to_string(r.outcomes.size()) + " outcomes, but " + path +
                               " holds " + std::to_string(s.outcome_names.size()));
    }
    if (!r.channels.empty() && r.channels.size() != s.channel_names.size() * points) {
      throw std::runtime_error("sweep record " + std::to_string(r.index) + ": " +
                               std::to_string(r.channels.size()) + " channel values, but " + path +
                               " holds " + std::to_string(s.channel_names.size() * points));
    }
    const int c = r.status_code;
    WriteRow(code.id(), H5T_NATIVE_INT, r.index, 0, &c);
    const char* text = r.status.c_str();
    WriteRow(status.id(), str.id(), r.index, 0, &text);
    text = r.reason.c_str();
    WriteRow(reason.id(), str.id(), r.index, 0, &text);
    text = r.config_hash.c_str();
    WriteRow(hash.id(), str.id(), r.index, 0, &text);
    WriteRow(wall.id(), H5T_NATIVE_DOUBLE, r.index, 0, &r.wall_time_s);
    if (!s.outcome_names.empty()) {
      WriteRow(outcomes.id(), H5T_NATIVE_DOUBLE, r.index, s.outcome_names.size(),
               r.outcomes.data());
    }
    if (!r.channels.empty()) {
      for (size_t j = 0; j < s.channel_names.size(); ++j) {
        WriteRow(channel_sets[j].id(), H5T_NATIVE_DOUBLE, r.index, points,
                 r.channels.data() + j * points);
      }
    }
  }
  h5::FlushFile(s.file.id());
}

SweepContents ReadSweepFile(const std::string& path) {
  const OpenedSweep s = OpenSweep(path, h5::Mode::kReadOnly);
  const hid_t g = s.group.id();
  const hsize_t n = s.variants;
  SweepContents out;
  SweepHeader& h = out.header;
  h.name = h5::ReadStringAttribute(g, "name");
  h.description = h5::ReadStringAttribute(g, "description");
  h.design = h5::ReadStringAttribute(g, "design");
  h.spec_toml = h5::ReadStringAttribute(g, "spec_toml");
  h.base_config_toml = h5::ReadStringAttribute(g, "base_config_toml");
  h.identity = h5::ReadStringAttribute(g, "identity");
  h.shard = h5::ReadStringAttribute(g, "shard");
  h.provenance_text = h5::ReadStringAttribute(g, "provenance");
  h.factor_names = s.factor_names;
  const hsize_t k = s.factor_names.size();
  // Files written before categorical factors have no labels: every factor numeric.
  h.factor_labels.assign(k, "");
  if (h5::Exists(g, "factor_labels")) {
    h5::RequireShape(g, "factor_labels", {k}, "one per factor_names");
    h.factor_labels = ReadStrings(g, "factor_labels");
  }
  h.factors =
      Rows(ReadTable(g, "factors", n, k, "a row per variant, a column per factor_names"), n, k);
  h.layout.outcome_names = s.outcome_names;
  h.layout.outcome_units = ReadStrings(g, "outcome_units");
  h.layout.outcome_descriptions = ReadStrings(g, "outcome_descriptions");
  h.layout.channel_names = s.channel_names;
  h.layout.channel_points = static_cast<int>(s.channel_points);
  if (!s.channel_names.empty()) {
    Handle c = h5::OpenGroup(g, "channels", false);
    for (const std::string& name : s.channel_names) {
      Handle set = h5::OpenDataset(c.id(), name);
      h.layout.channel_units.push_back(h5::ReadStringAttribute(set.id(), "units"));
      h.layout.channel_descriptions.push_back(h5::ReadStringAttribute(set.id(), "description"));
    }
  }
  out.status_code = ReadStatusCodes(s);
  out.status = ReadStrings(g, "status");
  out.reason = ReadStrings(g, "reason");
  out.wall_time_s = ReadTable(g, "wall_time_s", n, 0, "one per variant");
  const hsize_t m = s.outcome_names.size();
  out.outcomes =
      Rows(ReadTable(g, "outcomes", n, m, "a row per variant, a column per outcome_names"), n, m);
  return out;
}

SweepState ReadSweepState(const std::string& path) {
  const OpenedSweep s = OpenSweep(path, h5::Mode::kReadOnly);
  SweepState out;
  out.identity = h5::ReadStringAttribute(s.group.id(), "identity");
  out.shard = h5::ReadStringAttribute(s.group.id(), "shard");
  out.status_code = ReadStatusCodes(s);
  return out;
}

std::vector<std::vector<double>> ReadSweepChannel(const std::string& path,
                                                  const std::string& channel) {
  const OpenedSweep s = OpenSweep(path, h5::Mode::kReadOnly);
  if (std::find(s.channel_names.begin(), s.channel_names.end(), channel) == s.channel_names.end()) {
    std::string valid;
    for (const std::string& name : s.channel_names) valid += (valid.empty() ? "" : ", ") + name;
    throw std::runtime_error(path + ": no sweep channel " + channel +
                             " (the file holds: " + (valid.empty() ? "none" : valid) + ")");
  }
  Handle c = h5::OpenGroup(s.group.id(), "channels", false);
  const hsize_t n = s.variants, p = s.channel_points;
  return Rows(ReadTable(c.id(), channel, n, p, "a row per variant"), n, p);
}

VariantRecord ReadVariantRecord(const std::string& path, std::uint64_t index) {
  const OpenedSweep s = OpenSweep(path, h5::Mode::kReadOnly);
  CheckVariant(s, index);
  const hid_t g = s.group.id();
  VariantRecord r;
  r.index = index;
  Handle str = VlenStringType();
  auto read_string = [&](const char* name) {
    Handle set = h5::OpenDataset(g, name);
    char* p = nullptr;
    ReadRow(set.id(), str.id(), index, 0, &p);
    std::string text = p ? p : "";
    H5free_memory(p);
    return text;
  };
  {
    Handle set = h5::OpenDataset(g, "status_code");
    ReadRow(set.id(), H5T_NATIVE_INT, index, 0, &r.status_code);
  }
  r.status = read_string("status");
  r.reason = read_string("reason");
  r.config_hash = read_string("config_hash");
  {
    Handle set = h5::OpenDataset(g, "wall_time_s");
    ReadRow(set.id(), H5T_NATIVE_DOUBLE, index, 0, &r.wall_time_s);
  }
  const size_t m = s.outcome_names.size();
  r.outcomes.resize(m);
  if (m) {
    Handle set = h5::OpenDataset(g, "outcomes");
    ReadRow(set.id(), H5T_NATIVE_DOUBLE, index, m, r.outcomes.data());
  }
  if (!s.channel_names.empty()) {
    const size_t points = s.channel_points;
    r.channels.resize(s.channel_names.size() * points);
    Handle c = h5::OpenGroup(g, "channels", false);
    for (size_t j = 0; j < s.channel_names.size(); ++j) {
      Handle set = h5::OpenDataset(c.id(), s.channel_names[j]);
      ReadRow(set.id(), H5T_NATIVE_DOUBLE, index, points, r.channels.data() + j * points);
    }
  }
  return r;
}

}  // namespace genu
