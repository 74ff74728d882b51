// HDF5 result and sweep files through genu's readers. The input does not mutate HDF5's own
// binary format (that fuzzes the HDF5 library, not genu): it edits a valid file of each kind
// through the HDF5 API, deleting or replacing datasets with others of any rank, shape and type
// and attributes with other values or types, so that every reader meets wrong shapes, lengths,
// types, schema versions and status codes. A bad file is an exception, never a crash.
#include <filesystem>
#include <vector>

#include "fuzz/fuzz_input.h"
#include "infra/h5.h"
#include "results/run_file.h"
#include "sweep/analysis.h"
#include "sweep/sweep_file.h"
#include "tests/small_sweep_header.h"

namespace {

namespace fs = std::filesystem;
using genu::h5::Handle;

// The input, read a byte at a time (zeros once it is used up).
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t Next() { return pos_ < size_ ? data_[pos_++] : 0; }
  bool done() const { return pos_ >= size_; }
  std::string Word() {
    std::string s;
    for (int n = Next() % 8; n > 0; --n) s += static_cast<char>(Next());
    return s;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
};

std::string BaseFile(bool sweep) {
  const fs::path dir =
      fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  const std::string path =
      (dir / ("genu_fuzz_base_" + std::to_string(::getpid()) + (sweep ? "_sweep.h5" : "_run.h5")))
          .string();
  if (sweep) {
    genu::CreateSweepFile(path, genu::test::SmallSweepHeader(4));
    genu::VariantRecord r;
    r.index = 1;
    r.status_code = genu::kVariantCompleted;
    r.status = "completed";
    r.outcomes = {1.0, 2.0};
    r.channels = {0, 1, 2, 3};
    genu::WriteRecords(path, {r});
  } else {
    genu::SimulationResult r;
    r.channels.push_back({"time_s", "s", "time", {0.0, 0.1, 0.2}});
    r.channels.push_back({"flexion_deg", "deg", "knee flexion", {0.0, 1.0, 2.0}});
    r.outcomes.push_back({"peak_flexion_deg", 2.0, "deg", "largest flexion"});
    genu::Config config;
    config.MergeToml("[activity]\nduration_s = 1.0\n", "fuzz", true);
    genu::WriteSingleRun(path, r, config, genu::CurrentProvenance("2026-01-01T00:00:00Z"));
  }
  return path;
}

const std::vector<std::string> kRunSets = {"runs/000000/channels/time_s",
                                           "runs/000000/channels/flexion_deg",
                                           "runs/000000/outcomes/peak_flexion_deg",
                                           "runs/000000/config/resolved_toml",
                                           "runs/000000/outcome_table",
                                           "runs/000000/channels",
                                           "runs/000000/provenance",
                                           "runs"};
const std::vector<std::string> kSweepSets = {"sweep/factors",
                                             "sweep/factor_names",
                                             "sweep/status_code",
                                             "sweep/status",
                                             "sweep/reason",
                                             "sweep/config_hash",
                                             "sweep/wall_time_s",
                                             "sweep/outcomes",
                                             "sweep/outcome_names",
                                             "sweep/outcome_units",
                                             "sweep/outcome_descriptions",
                                             "sweep/channel_order",
                                             "sweep/activity_pct_axis",
                                             "sweep/channels/flexion_deg",
                                             "sweep/channels"};
const std::vector<std::pair<std::string, std::string>> kRunAttributes = {
    {"/", "format"},
    {"/", "schema_version"},
    {"runs/000000", "status"},
    {"runs/000000/provenance", "wall_time_s"},
    {"runs/000000/channels/time_s", "units"}};
const std::vector<std::pair<std::string, std::string>> kSweepAttributes = {
    {"sweep", "schema"},
    {"sweep", "identity"},
    {"sweep", "shard"},
    {"sweep", "name"},
    {"sweep/channels/flexion_deg", "units"}};

// Replaces (or adds) dataset `path` by one of the input's rank, shape and type.
void ReplaceDataset(hid_t file, const std::string& path, Bytes& in) {
  H5Ldelete(file, path.c_str(), H5P_DEFAULT);
  const int kind = in.Next() % 5;
  if (kind == 0) return;  // deleted
  const int rank = in.Next() % 3;
  hsize_t dims[2] = {static_cast<hsize_t>(in.Next() % 9), static_cast<hsize_t>(in.Next() % 9)};
  Handle space(rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims, nullptr));
  Handle type(kind == 1   ? H5Tcopy(H5T_NATIVE_DOUBLE)
              : kind == 2 ? H5Tcopy(H5T_NATIVE_INT)
                          : H5Tcopy(H5T_C_S1));
  if (kind == 3) H5Tset_size(type.id(), H5T_VARIABLE);
  if (kind == 4) H5Tset_size(type.id(), 1 + in.Next() % 16);
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Handle set(
      H5Dcreate2(file, path.c_str(), type.id(), space.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!set.valid()) return;
  const hssize_t n = H5Sget_simple_extent_npoints(space.id());
  if (kind == 1 || kind == 2) {
    std::vector<double> values(static_cast<std::size_t>(n));
    for (double& v : values) v = static_cast<double>(static_cast<std::int8_t>(in.Next()));
    H5Dwrite(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  } else if (kind == 3) {
    std::vector<std::string> words(static_cast<std::size_t>(n));
    std::vector<const char*> p;
    for (std::string& w : words) {
      w = in.Word();
      p.push_back(w.c_str());
    }
    H5Dwrite(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data());
  }
}

// Replaces attribute `name` of `object` by a string of the input or by a number.
void ReplaceAttribute(hid_t file, const std::string& object, const std::string& name, Bytes& in) {
  Handle o(H5Oopen(file, object.c_str(), H5P_DEFAULT));
  if (!o.valid()) return;
  if (in.Next() % 2) {
    const std::string value = in.Next() % 2 ? std::string("99") : in.Word();
    genu::h5::WriteStringAttribute(o.id(), name, value);
    return;
  }
  if (H5Aexists(o.id(), name.c_str()) > 0) H5Adelete(o.id(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr(
      H5Acreate2(o.id(), name.c_str(), H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, H5P_DEFAULT));
  const double value = in.Next();
  if (attr.valid()) H5Awrite(attr.id(), H5T_NATIVE_DOUBLE, &value);
}

void ReadAll(const std::string& path, bool sweep) {
  if (!sweep) {
    for (const std::string& run : genu::ListRuns(path)) genu::ReadRun(path, run);
    return;
  }
  const genu::SweepContents c = genu::ReadSweepFile(path);
  genu::MainEffects(c);
  genu::SobolIndices(c);
  genu::ReadSweepState(path);
  for (const std::string& channel : c.header.layout.channel_names) {
    genu::ReadSweepChannel(path, channel);
  }
  for (std::uint64_t i = 0; i < 4; ++i) {
    try {
      genu::ReadVariantRecord(path, i);
    } catch (const std::exception&) {
    }
  }
  genu::VariantRecord r;
  r.index = 2;
  r.outcomes.assign(c.header.layout.outcome_names.size(), 0.5);
  genu::WriteRecords(path, {r});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string bases[2] = {BaseFile(false), BaseFile(true)};
  Bytes in(data, size);
  const bool sweep = in.Next() % 2;
  const std::string path = genu::fuzz::InputFile(nullptr, 0, sweep ? "_sweep.h5" : "_run.h5");
  fs::copy_file(bases[sweep], path, fs::copy_options::overwrite_existing);
  {
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    if (!file.valid()) return 0;
    for (int edit = 0; edit < 4 && !in.done(); ++edit) {
      if (in.Next() % 2) {
        const auto& sets = sweep ? kSweepSets : kRunSets;
        ReplaceDataset(file.id(), sets[in.Next() % sets.size()], in);
      } else {
        const auto& attributes = sweep ? kSweepAttributes : kRunAttributes;
        const auto& [object, name] = attributes[in.Next() % attributes.size()];
        ReplaceAttribute(file.id(), object, name, in);
      }
    }
  }
  try {
    ReadAll(path, sweep);
  } catch (const std::exception&) {
  }
  return 0;
}
