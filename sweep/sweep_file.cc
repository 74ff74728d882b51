#include "sweep/sweep_file.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "results/h5.h"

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

void Check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: cannot " + what);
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
  Handle set(
      H5Dcreate2(parent, name.c_str(), type, space.id(), H5P_DEFAULT, plist.id(), H5P_DEFAULT));
  if (!set.valid()) throw std::runtime_error("HDF5: cannot create dataset " + name);
  return set;
}

void WriteStrings(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  Handle type = VlenStringType();
  Handle set = CreateTable(parent, name, type.id(), values.size(), 0, nullptr);
  std::vector<const char*> p;
  for (const std::string& s : values) p.push_back(s.c_str());
  if (!values.empty()) {
    Check(H5Dwrite(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "write " + name);
  }
}

std::vector<std::string> ReadStrings(hid_t parent, const std::string& name) {
  Handle set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT));
  if (!set.valid()) throw std::runtime_error("HDF5: no dataset " + name);
  Handle space(H5Dget_space(set.id()));
  const hssize_t n = H5Sget_simple_extent_npoints(space.id());
  std::vector<char*> p(static_cast<size_t>(n), nullptr);
  Handle type = VlenStringType();
  if (n > 0)
    Check(H5Dread(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "read " + name);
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
  Check(H5Sselect_hyperslab(space.id(), H5S_SELECT_SET, start, nullptr, count, nullptr),
        "select a row");
  Handle mem(H5Screate_simple(cols ? 2 : 1, count, nullptr));
  Check(write ? H5Dwrite(set, type, mem.id(), space.id(), H5P_DEFAULT, data)
              : H5Dread(set, type, mem.id(), space.id(), H5P_DEFAULT, data),
        write ? "write a row" : "read a row");
}
void WriteRow(hid_t set, hid_t type, hsize_t row, hsize_t cols, const void* data) {
  TransferRow(set, type, row, cols, const_cast<void*>(data), true);
}
void ReadRow(hid_t set, hid_t type, hsize_t row, hsize_t cols, void* data) {
  TransferRow(set, type, row, cols, data, false);
}

std::vector<double> ReadAll(hid_t parent, const std::string& name, hsize_t* rows, hsize_t* cols) {
  Handle set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT));
  if (!set.valid()) throw std::runtime_error("HDF5: no dataset " + name);
  Handle space(H5Dget_space(set.id()));
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(space.id(), dims, nullptr);
  if (rank == 1) dims[1] = 1;
  std::vector<double> out(dims[0] * dims[1]);
  if (!out.empty()) {
    Check(H5Dread(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
          "read " + name);
  }
  *rows = dims[0];
  *cols = dims[1];
  return out;
}

std::vector<std::vector<double>> Rows(const std::vector<double>& flat, hsize_t rows, hsize_t cols) {
  std::vector<std::vector<double>> out(rows);
  for (hsize_t i = 0; i < rows; ++i) {
    out[i].assign(flat.begin() + i * cols, flat.begin() + (i + 1) * cols);
  }
  return out;
}

}  // namespace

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
  {
    Handle set = CreateTable(g.id(), "factors", H5T_NATIVE_DOUBLE, n, k, &kNaN);
    std::vector<double> flat;
    for (const auto& row : h.factors) flat.insert(flat.end(), row.begin(), row.end());
    if (!flat.empty()) {
      Check(H5Dwrite(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, flat.data()),
            "write factors");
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
  Handle file = h5::OpenFile(path, h5::Mode::kReadWrite);
  Handle g = h5::OpenGroup(file.id(), "sweep", false);
  const std::vector<std::string> outcome_names = ReadStrings(g.id(), "outcome_names");
  const std::vector<std::string> layout_channels = ReadStrings(g.id(), "channel_order");
  hsize_t points = 0;
  std::vector<Handle> channel_sets;
  if (!layout_channels.empty()) {
    points = h5::ReadChannel(g.id(), "activity_pct_axis").size();
    Handle c = h5::OpenGroup(g.id(), "channels", false);
    for (const std::string& name : layout_channels) {
      channel_sets.emplace_back(H5Dopen2(c.id(), name.c_str(), H5P_DEFAULT));
    }
  }
  Handle code(H5Dopen2(g.id(), "status_code", H5P_DEFAULT));
  Handle status(H5Dopen2(g.id(), "status", H5P_DEFAULT));
  Handle reason(H5Dopen2(g.id(), "reason", H5P_DEFAULT));
  Handle hash(H5Dopen2(g.id(), "config_hash", H5P_DEFAULT));
  Handle wall(H5Dopen2(g.id(), "wall_time_s", H5P_DEFAULT));
  Handle outcomes(H5Dopen2(g.id(), "outcomes", H5P_DEFAULT));
  Handle str = VlenStringType();
  for (const VariantRecord& r : records) {
    const int c = r.status_code;
    WriteRow(code.id(), H5T_NATIVE_INT, r.index, 0, &c);
    const char* s = r.status.c_str();
    WriteRow(status.id(), str.id(), r.index, 0, &s);
    const char* why = r.reason.c_str();
    WriteRow(reason.id(), str.id(), r.index, 0, &why);
    const char* hs = r.config_hash.c_str();
    WriteRow(hash.id(), str.id(), r.index, 0, &hs);
    WriteRow(wall.id(), H5T_NATIVE_DOUBLE, r.index, 0, &r.wall_time_s);
    if (r.outcomes.size() != outcome_names.size()) {
      throw std::runtime_error("sweep record " + std::to_string(r.index) +
                               ": outcome count differs from the file's");
    }
    if (!outcome_names.empty()) {
      WriteRow(outcomes.id(), H5T_NATIVE_DOUBLE, r.index, outcome_names.size(), r.outcomes.data());
    }
    if (!r.channels.empty()) {
      if (r.channels.size() != layout_channels.size() * points) {
        throw std::runtime_error("sweep record " + std::to_string(r.index) +
                                 ": channel size differs from the file's");
      }
      for (size_t j = 0; j < layout_channels.size(); ++j) {
        WriteRow(channel_sets[j].id(), H5T_NATIVE_DOUBLE, r.index, points,
                 r.channels.data() + j * points);
      }
    }
  }
}

SweepContents ReadSweepFile(const std::string& path) {
  Handle file = h5::OpenFile(path, h5::Mode::kReadOnly);
  if (!h5::Exists(file.id(), "sweep")) throw std::runtime_error(path + ": not a genu sweep file");
  Handle g = h5::OpenGroup(file.id(), "sweep", false);
  SweepContents out;
  SweepHeader& h = out.header;
  h.name = h5::ReadStringAttribute(g.id(), "name");
  h.description = h5::ReadStringAttribute(g.id(), "description");
  h.design = h5::ReadStringAttribute(g.id(), "design");
  h.spec_toml = h5::ReadStringAttribute(g.id(), "spec_toml");
  h.base_config_toml = h5::ReadStringAttribute(g.id(), "base_config_toml");
  h.identity = h5::ReadStringAttribute(g.id(), "identity");
  h.shard = h5::ReadStringAttribute(g.id(), "shard");
  h.provenance_text = h5::ReadStringAttribute(g.id(), "provenance");
  h.factor_names = ReadStrings(g.id(), "factor_names");
  hsize_t rows = 0, cols = 0;
  std::vector<double> f = ReadAll(g.id(), "factors", &rows, &cols);
  h.factors = Rows(f, rows, h.factor_names.empty() ? 0 : cols);
  const hsize_t n = rows;
  h.layout.outcome_names = ReadStrings(g.id(), "outcome_names");
  h.layout.outcome_units = ReadStrings(g.id(), "outcome_units");
  h.layout.outcome_descriptions = ReadStrings(g.id(), "outcome_descriptions");
  h.layout.channel_names = ReadStrings(g.id(), "channel_order");
  if (h5::Exists(g.id(), "activity_pct_axis")) {
    h.layout.channel_points = static_cast<int>(h5::ReadChannel(g.id(), "activity_pct_axis").size());
    Handle c = h5::OpenGroup(g.id(), "channels", false);
    for (const std::string& name : h.layout.channel_names) {
      Handle set(H5Dopen2(c.id(), name.c_str(), H5P_DEFAULT));
      h.layout.channel_units.push_back(h5::ReadStringAttribute(set.id(), "units"));
      h.layout.channel_descriptions.push_back(h5::ReadStringAttribute(set.id(), "description"));
    }
  }
  {
    Handle set(H5Dopen2(g.id(), "status_code", H5P_DEFAULT));
    out.status_code.resize(n);
    if (n) {
      Check(
          H5Dread(set.id(), H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.status_code.data()),
          "read status_code");
    }
  }
  out.status = ReadStrings(g.id(), "status");
  out.reason = ReadStrings(g.id(), "reason");
  out.wall_time_s = ReadAll(g.id(), "wall_time_s", &rows, &cols);
  const std::vector<double> o = ReadAll(g.id(), "outcomes", &rows, &cols);
  out.outcomes = Rows(o, n, h.layout.outcome_names.size());
  return out;
}

SweepState ReadSweepState(const std::string& path) {
  Handle file = h5::OpenFile(path, h5::Mode::kReadOnly);
  if (!h5::Exists(file.id(), "sweep")) throw std::runtime_error(path + ": not a genu sweep file");
  Handle g = h5::OpenGroup(file.id(), "sweep", false);
  SweepState out;
  out.identity = h5::ReadStringAttribute(g.id(), "identity");
  out.shard = h5::ReadStringAttribute(g.id(), "shard");
  Handle set(H5Dopen2(g.id(), "status_code", H5P_DEFAULT));
  Handle space(H5Dget_space(set.id()));
  out.status_code.resize(static_cast<size_t>(H5Sget_simple_extent_npoints(space.id())));
  if (!out.status_code.empty()) {
    Check(H5Dread(set.id(), H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.status_code.data()),
          "read status_code");
  }
  return out;
}

std::vector<std::vector<double>> ReadSweepChannel(const std::string& path,
                                                  const std::string& channel) {
  Handle file = h5::OpenFile(path, h5::Mode::kReadOnly);
  Handle c = h5::OpenGroup(file.id(), "sweep/channels", false);
  hsize_t rows = 0, cols = 0;
  const std::vector<double> flat = ReadAll(c.id(), channel, &rows, &cols);
  return Rows(flat, rows, cols);
}

VariantRecord ReadVariantRecord(const std::string& path, std::uint64_t index) {
  Handle file = h5::OpenFile(path, h5::Mode::kReadOnly);
  Handle g = h5::OpenGroup(file.id(), "sweep", false);
  VariantRecord r;
  r.index = index;
  Handle str = VlenStringType();
  auto read_string = [&](const char* name) {
    Handle set(H5Dopen2(g.id(), name, H5P_DEFAULT));
    char* p = nullptr;
    ReadRow(set.id(), str.id(), index, 0, &p);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  };
  {
    Handle set(H5Dopen2(g.id(), "status_code", H5P_DEFAULT));
    ReadRow(set.id(), H5T_NATIVE_INT, index, 0, &r.status_code);
  }
  r.status = read_string("status");
  r.reason = read_string("reason");
  r.config_hash = read_string("config_hash");
  {
    Handle set(H5Dopen2(g.id(), "wall_time_s", H5P_DEFAULT));
    ReadRow(set.id(), H5T_NATIVE_DOUBLE, index, 0, &r.wall_time_s);
  }
  const size_t m = ReadStrings(g.id(), "outcome_names").size();
  r.outcomes.resize(m);
  if (m) {
    Handle set(H5Dopen2(g.id(), "outcomes", H5P_DEFAULT));
    ReadRow(set.id(), H5T_NATIVE_DOUBLE, index, m, r.outcomes.data());
  }
  const std::vector<std::string> order = ReadStrings(g.id(), "channel_order");
  if (!order.empty()) {
    const size_t points = h5::ReadChannel(g.id(), "activity_pct_axis").size();
    r.channels.resize(order.size() * points);
    Handle c = h5::OpenGroup(g.id(), "channels", false);
    for (size_t j = 0; j < order.size(); ++j) {
      Handle set(H5Dopen2(c.id(), order[j].c_str(), H5P_DEFAULT));
      ReadRow(set.id(), H5T_NATIVE_DOUBLE, index, points, r.channels.data() + j * points);
    }
  }
  return r;
}

}  // namespace genu
