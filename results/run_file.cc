#include "results/run_file.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <stdexcept>

#include "infra/durable.h"
#include "infra/h5.h"
#include "infra/version.h"

namespace genu {
namespace {

std::string RunGroup(const std::string& name) { return "runs/" + name; }

void WriteScalar(hid_t parent, const std::string& name, double value, const std::string& units,
                 const std::string& description) {
  h5::WriteChannel(parent, name, std::span<const double>(&value, 1), units, description);
}

void WriteText(hid_t parent, const std::string& name, const std::string& text) {
  h5::Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), std::max<size_t>(text.size(), 1));
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  h5::Handle space(H5Screate(H5S_SCALAR));
  h5::Handle set(h5::Check(H5Dcreate2(parent, name.c_str(), type.id(), space.id(), H5P_DEFAULT,
                                      H5P_DEFAULT, H5P_DEFAULT),
                           parent, name, "create the dataset"));
  const std::string padded = text.empty() ? std::string(1, '\0') : text;
  h5::Check(H5Dwrite(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()), parent,
            name, "write the dataset");
}

std::string ReadText(hid_t parent, const std::string& name) {
  h5::RequireShape(parent, name, {}, "one text");
  h5::Handle set = h5::OpenDataset(parent, name);
  h5::Handle type(H5Dget_type(set.id()));
  if (H5Tget_class(type.id()) != H5T_STRING || H5Tis_variable_str(type.id()) > 0) {
    h5::Fail(parent, name, "not a fixed-length string");
  }
  std::string out(H5Tget_size(type.id()), '\0');
  h5::Check(H5Dread(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), parent, name,
            "read the dataset");
  const size_t nul = out.find('\0');
  if (nul != std::string::npos) out.resize(nul);
  return out;
}

// Names of the links in a group, in creation order when tracked, else alphabetical.
std::vector<std::string> Members(hid_t group) {
  std::vector<std::string> names;
  H5Literate(
      group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->push_back(name);
        return 0;
      },
      &names);
  return names;
}

h5::Handle CreateOrderedGroup(hid_t parent, const std::string& path) {
  // Track creation order so channels read back in the order they were written.
  h5::Handle gcpl(H5Pcreate(H5P_GROUP_CREATE));
  H5Pset_link_creation_order(gcpl.id(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  h5::Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  return h5::Handle(h5::Check(H5Gcreate2(parent, path.c_str(), lcpl.id(), gcpl.id(), H5P_DEFAULT),
                              parent, path, "create the group"));
}

std::vector<std::string> OrderedMembers(hid_t group) {
  std::vector<std::string> names;
  const herr_t rc = H5Literate(
      group, H5_INDEX_CRT_ORDER, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
        static_cast<std::vector<std::string>*>(data)->push_back(name);
        return 0;
      },
      &names);
  return rc < 0 ? Members(group) : names;
}

// The outcomes again as one compound dataset (name, value, units), which pandas reads as a
// table: pd.DataFrame(f["runs/000000/outcome_table"][:]).
void WriteOutcomeTable(hid_t parent, const std::vector<Outcome>& outcomes) {
  struct Row {
    const char* name;
    double value;
    const char* units;
  };
  std::vector<Row> rows;
  for (const Outcome& o : outcomes) rows.push_back({o.name.c_str(), o.value, o.units.c_str()});
  h5::Handle text(H5Tcopy(H5T_C_S1));
  H5Tset_size(text.id(), H5T_VARIABLE);
  H5Tset_cset(text.id(), H5T_CSET_UTF8);
  h5::Handle type(H5Tcreate(H5T_COMPOUND, sizeof(Row)));
  H5Tinsert(type.id(), "name", HOFFSET(Row, name), text.id());
  H5Tinsert(type.id(), "value", HOFFSET(Row, value), H5T_NATIVE_DOUBLE);
  H5Tinsert(type.id(), "units", HOFFSET(Row, units), text.id());
  const hsize_t n = rows.size();
  h5::Handle space(H5Screate_simple(1, &n, nullptr));
  h5::Handle set(h5::Check(H5Dcreate2(parent, "outcome_table", type.id(), space.id(), H5P_DEFAULT,
                                      H5P_DEFAULT, H5P_DEFAULT),
                           parent, "outcome_table", "create the dataset"));
  if (n > 0) {
    h5::Check(H5Dwrite(set.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), parent,
              "outcome_table", "write the dataset");
  }
}

// Opens a result file for reading: a genu result file of the schema this build reads.
h5::Handle OpenResultFile(const std::string& path) {
  h5::Handle file = h5::OpenFile(path, h5::Mode::kReadOnly);
  if (!h5::Exists(file.id(), "runs")) {
    throw std::runtime_error(path + ": not a genu result file (no /runs group)");
  }
  h5::RequireStringAttribute(file.id(), "format", "genu-results");
  h5::RequireStringAttribute(file.id(), "schema_version", std::to_string(kResultsSchemaVersion));
  return file;
}

}  // namespace

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buffer;
}

Provenance CurrentProvenance(const std::string& start_time_utc,
                             const DependencyVersions& more_dependencies) {
  Provenance p;
  p.genu_version = Version();
  p.git_commit = GitCommit();
  p.build_flags = BuildFlags();
  DependencyVersions deps = EngineDependencyVersions();
  deps.push_back({"HDF5", h5::LibraryVersion()});
  deps.insert(deps.end(), more_dependencies.begin(), more_dependencies.end());
  for (const auto& [name, version] : deps) {
    p.dependencies += (p.dependencies.empty() ? "" : "; ") + name + " " + version;
  }
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  p.host = host;
  p.start_time_utc = start_time_utc;
  return p;
}

std::string Fnv1a64(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

const Channel* RunRecord::Find(const std::string& channel) const {
  for (const Channel& c : channels) {
    if (c.name == channel) return &c;
  }
  return nullptr;
}

namespace {

void WriteRunFile(const std::string& path, const SimulationResult& result, const Config& config,
                  const Provenance& provenance) {
  h5::Handle file = h5::OpenFile(path, h5::Mode::kCreate);
  h5::WriteStringAttribute(file.id(), "format", "genu-results");
  h5::WriteStringAttribute(file.id(), "schema_version", std::to_string(kResultsSchemaVersion));
  const std::string run = RunGroup("000000");
  h5::Handle group = CreateOrderedGroup(file.id(), run);
  h5::WriteStringAttribute(group.id(), "status", RunStatusName(result.status));
  h5::WriteStringAttribute(group.id(), "reason", result.reason);

  h5::Handle channels = CreateOrderedGroup(group.id(), "channels");
  for (const Channel& c : result.channels) {
    h5::WriteChannel(channels.id(), c.name, c.values, c.units, c.description);
    h5::Handle set = h5::OpenDataset(channels.id(), c.name);
    // Every channel shares the time axis; flexion and activity % are alternative axes.
    h5::WriteStringAttribute(set.id(), "axis", "time_s");
  }
  h5::Handle outcomes = CreateOrderedGroup(group.id(), "outcomes");
  for (const Outcome& o : result.outcomes) {
    WriteScalar(outcomes.id(), o.name, o.value, o.units, o.description);
  }
  WriteOutcomeTable(group.id(), result.outcomes);
  h5::Handle cfg = h5::OpenGroup(group.id(), "config", true);
  const std::string toml = config.ToToml();
  WriteText(cfg.id(), "resolved_toml", toml);
  h5::WriteStringAttribute(cfg.id(), "hash_fnv1a64", Fnv1a64(toml));

  h5::Handle prov = h5::OpenGroup(group.id(), "provenance", true);
  h5::WriteStringAttribute(prov.id(), "genu_version", provenance.genu_version);
  h5::WriteStringAttribute(prov.id(), "git_commit", provenance.git_commit);
  h5::WriteStringAttribute(prov.id(), "build_flags", provenance.build_flags);
  h5::WriteStringAttribute(prov.id(), "dependencies", provenance.dependencies);
  h5::WriteStringAttribute(prov.id(), "host", provenance.host);
  h5::WriteStringAttribute(prov.id(), "start_time_utc", provenance.start_time_utc);
  h5::WriteStringAttribute(prov.id(), "wall_time_s", std::to_string(provenance.wall_time_s));
  h5::FlushFile(file.id());
}

}  // namespace

void WriteSingleRun(const std::string& path, const SimulationResult& result, const Config& config,
                    const Provenance& provenance) {
  WriteDurably(
      path, [&](const std::string& tmp) { WriteRunFile(tmp, result, config, provenance); },
      [&](const std::string& tmp) {
        const RunRecord back = ReadRun(tmp, "000000");
        if (back.channels.size() != result.channels.size() ||
            back.outcomes.size() != result.outcomes.size()) {
          throw std::runtime_error(tmp +
                                   ": reads back with another number of channels or outcomes");
        }
      });
}

std::vector<std::string> ListRuns(const std::string& path) {
  h5::Handle file = OpenResultFile(path);
  h5::Handle runs = h5::OpenGroup(file.id(), "runs", false);
  return Members(runs.id());
}

bool IsResultFile(const std::string& path) {
  try {
    h5::Handle file = h5::OpenFile(path, h5::Mode::kReadOnly);
    return h5::ReadStringAttribute(file.id(), "format") == "genu-results";
  } catch (const std::exception&) {
    return false;
  }
}

RunRecord ReadRun(const std::string& path, const std::string& run_name) {
  h5::Handle file = OpenResultFile(path);
  h5::Handle group = h5::OpenGroup(file.id(), RunGroup(run_name), false);
  RunRecord r;
  r.name = run_name;
  r.status = h5::ReadStringAttribute(group.id(), "status");
  r.reason = h5::ReadStringAttribute(group.id(), "reason");
  h5::Handle channels = h5::OpenGroup(group.id(), "channels", false);
  // Every channel is sampled on the same instants: all have the length of the first.
  std::string first;
  std::vector<hsize_t> samples;
  for (const std::string& name : OrderedMembers(channels.id())) {
    const std::vector<hsize_t> dims = h5::Shape(channels.id(), name);
    if (first.empty()) {
      first = name;
      samples = dims;
    }
    h5::RequireShape(channels.id(), name, samples,
                     "every channel has the samples of the run's first channel, " + first);
    h5::Handle set = h5::OpenDataset(channels.id(), name);
    r.channels.push_back({name, h5::ReadStringAttribute(set.id(), "units"),
                          h5::ReadStringAttribute(set.id(), "description"),
                          h5::ReadChannel(channels.id(), name)});
  }
  h5::Handle outcomes = h5::OpenGroup(group.id(), "outcomes", false);
  for (const std::string& name : OrderedMembers(outcomes.id())) {
    h5::RequireShape(outcomes.id(), name, {1}, "an outcome is one value");
    h5::Handle set = h5::OpenDataset(outcomes.id(), name);
    const std::vector<double> v = h5::ReadChannel(outcomes.id(), name);
    r.outcomes.push_back({name, v[0], h5::ReadStringAttribute(set.id(), "units"),
                          h5::ReadStringAttribute(set.id(), "description")});
  }
  h5::Handle cfg = h5::OpenGroup(group.id(), "config", false);
  r.config_toml = ReadText(cfg.id(), "resolved_toml");
  r.config_hash = h5::ReadStringAttribute(cfg.id(), "hash_fnv1a64");
  h5::Handle prov = h5::OpenGroup(group.id(), "provenance", false);
  Provenance& p = r.provenance;
  p.genu_version = h5::ReadStringAttribute(prov.id(), "genu_version");
  p.git_commit = h5::ReadStringAttribute(prov.id(), "git_commit");
  p.build_flags = h5::ReadStringAttribute(prov.id(), "build_flags");
  p.dependencies = h5::ReadStringAttribute(prov.id(), "dependencies");
  p.host = h5::ReadStringAttribute(prov.id(), "host");
  p.start_time_utc = h5::ReadStringAttribute(prov.id(), "start_time_utc");
  const std::string wall = h5::ReadStringAttribute(prov.id(), "wall_time_s");
  char* end = nullptr;
  p.wall_time_s = std::strtod(wall.c_str(), &end);
  if (wall.empty() || *end != '\0') {
    h5::Fail(prov.id(), "", "attribute wall_time_s = \"" + wall + "\" is not a number");
  }
  return r;
}

}  // namespace genu
