#include "infra/h5.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace genu::h5 {
namespace {

// The system's reason for the innermost failed call on HDF5's error stack ("No space left on
// device", from the file driver's "error message = '...'"), or "".
std::string SystemReason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto* out = static_cast<std::string*>(data);
        const std::string desc = e->desc ? e->desc : "";
        const std::string key = "error message = '";
        const size_t at = desc.find(key);
        if (out->empty() && at != std::string::npos) {
          const size_t start = at + key.size();
          *out = desc.substr(start, desc.find('\'', start) - start);
        }
        return 0;
      },
      &reason);
  return reason;
}

// A name HDF5 writes into a buffer (H5Iget_name, H5Fget_name), or "" when it has none.
std::string NameOf(ssize_t (*get)(hid_t, char*, size_t), hid_t id) {
  const ssize_t n = get(id, nullptr, 0);
  if (n <= 0) return "";
  std::string name(static_cast<size_t>(n) + 1, '\0');
  get(id, name.data(), name.size());
  name.resize(static_cast<size_t>(n));
  return name;
}

std::string ObjectName(hid_t id) { return NameOf(H5Iget_name, id); }

std::string FileName(hid_t id) {
  const std::string name = NameOf(H5Fget_name, id);
  return name.empty() ? "(unknown file)" : name;
}

void CloseId(hid_t id) {
  if (id < 0) return;
  switch (H5Iget_type(id)) {
    case H5I_FILE:
      H5Fclose(id);
      break;
    case H5I_GROUP:
      H5Gclose(id);
      break;
    case H5I_DATASET:
      H5Dclose(id);
      break;
    case H5I_DATASPACE:
      H5Sclose(id);
      break;
    case H5I_DATATYPE:
      H5Tclose(id);
      break;
    case H5I_ATTR:
      H5Aclose(id);
      break;
    case H5I_GENPROP_LST:
      H5Pclose(id);
      break;
    default:
      break;
  }
}

// A file whose close failed (its last writes hit a full disk) stays in HDF5's list of open
// files, on which the library's exit handler then crashes; genu closes every file itself
// (Handle), so the handler is not installed (H5dont_atexit must come before any other call).
struct NoExitHandler {
  NoExitHandler() { H5dont_atexit(); }
} no_exit_handler;

// HDF5 prints its own error stack to stderr by default; genu reports errors itself. Debian's
// build keeps that setting per thread: each thread that opens a file turns it off.
void SilenceErrorStackOfThisThread() {
  thread_local const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

}  // namespace

std::string Where(hid_t parent, const std::string& name) {
  std::string path = ObjectName(parent);
  if (!name.empty()) path += (path.empty() || path.back() != '/' ? "/" : "") + name;
  return FileName(parent) + ": " + (path.empty() ? "/" : path);
}

void Fail(hid_t parent, const std::string& name, const std::string& what) {
  throw std::runtime_error(Where(parent, name) + ": " + what);
}

hid_t Check(hid_t status, hid_t parent, const std::string& name, const std::string& what) {
  if (status >= 0) return status;
  const std::string reason = SystemReason();
  Fail(parent, name, "cannot " + what + (reason.empty() ? "" : " (" + reason + ")"));
}

Handle::Handle(hid_t id) : id_(id) {}
Handle::~Handle() { CloseId(id_); }
Handle::Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)) {}
Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    CloseId(id_);
    id_ = std::exchange(other.id_, -1);
  }
  return *this;
}

Handle OpenFile(const std::string& path, Mode mode) {
  SilenceErrorStackOfThisThread();
  hid_t id = -1;
  switch (mode) {
    case Mode::kCreate:
      id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      break;
    case Mode::kReadOnly:
      id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      break;
    case Mode::kReadWrite:
      id = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      break;
  }
  if (id < 0) {
    const std::string reason = SystemReason();
    throw std::runtime_error("HDF5: cannot " +
                             std::string(mode == Mode::kCreate ? "create " : "open ") + path +
                             (reason.empty() ? "" : " (" + reason + ")"));
  }
  return Handle(id);
}

void FlushFile(hid_t file) {
  const herr_t status = H5Fflush(file, H5F_SCOPE_GLOBAL);
  if (status < 0) {
    const std::string reason = SystemReason();
    throw std::runtime_error(FileName(file) + ": cannot write the file" +
                             (reason.empty() ? "" : " (" + reason + ")"));
  }
}

bool Exists(hid_t parent, const std::string& path) {
  // Check each prefix: H5Lexists fails (rather than answering false) on a missing parent.
  size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, pos);
    if (H5Lexists(parent, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

Handle OpenGroup(hid_t parent, const std::string& path, bool create) {
  if (Exists(parent, path)) {
    return Handle(Check(H5Gopen2(parent, path.c_str(), H5P_DEFAULT), parent, path, "open group"));
  }
  if (!create) Fail(parent, path, "no such group");
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  return Handle(Check(H5Gcreate2(parent, path.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), parent,
                      path, "create group"));
}

void WriteChannel(hid_t parent, const std::string& name, std::span<const double> values,
                  const std::string& units, const std::string& description) {
  const hsize_t n = values.size();
  Handle space(Check(H5Screate_simple(1, &n, nullptr), parent, name, "create the dataspace"));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (n > 0) {
    const hsize_t chunk = std::min<hsize_t>(n, 4096);
    H5Pset_chunk(dcpl.id(), 1, &chunk);
    H5Pset_shuffle(dcpl.id());
    H5Pset_deflate(dcpl.id(), 4);
  }
  Handle set(Check(H5Dcreate2(parent, name.c_str(), H5T_IEEE_F64LE, space.id(), H5P_DEFAULT,
                              dcpl.id(), H5P_DEFAULT),
                   parent, name, "create the dataset"));
  if (n > 0) {
    Check(H5Dwrite(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          parent, name, "write the dataset");
  }
  WriteStringAttribute(set.id(), "units", units);
  WriteStringAttribute(set.id(), "description", description);
}

std::vector<double> ReadChannel(hid_t parent, const std::string& name) {
  const std::vector<hsize_t> dims = Shape(parent, name);
  if (dims.size() != 1) {
    Fail(parent, name, "shape " + ShapeText(dims) + ", expected one dimension (a channel)");
  }
  Handle set = OpenDataset(parent, name);
  Handle type(H5Dget_type(set.id()));
  if (H5Tget_class(type.id()) != H5T_FLOAT && H5Tget_class(type.id()) != H5T_INTEGER) {
    Fail(parent, name, "not numbers (a channel holds float64 values)");
  }
  std::vector<double> values(dims[0]);
  if (!values.empty()) {
    Check(H5Dread(set.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
          parent, name, "read the dataset");
  }
  return values;
}

Handle OpenDataset(hid_t parent, const std::string& name) {
  if (!Exists(parent, name)) Fail(parent, name, "no such dataset");
  if (H5Oexists_by_name(parent, name.c_str(), H5P_DEFAULT) <= 0) {
    Fail(parent, name, "a dangling link, not a dataset");
  }
  H5O_info_t info;
  if (H5Oget_info_by_name(parent, name.c_str(), &info, H5P_DEFAULT) < 0 ||
      info.type != H5O_TYPE_DATASET) {
    Fail(parent, name, "not a dataset");
  }
  return Handle(
      Check(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), parent, name, "open the dataset"));
}

std::vector<hsize_t> Shape(hid_t parent, const std::string& name) {
  Handle set = OpenDataset(parent, name);
  Handle space(Check(H5Dget_space(set.id()), parent, name, "read the dataspace"));
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0) Fail(parent, name, "cannot read the dataspace");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
  return dims;
}

std::string ShapeText(const std::vector<hsize_t>& dims) {
  std::string out = "[";
  for (size_t i = 0; i < dims.size(); ++i) out += (i ? ", " : "") + std::to_string(dims[i]);
  return out + "]";
}

void RequireShape(hid_t parent, const std::string& name, const std::vector<hsize_t>& expected,
                  const std::string& rule) {
  const std::vector<hsize_t> dims = Shape(parent, name);
  if (dims != expected) {
    Fail(parent, name,
         "shape " + ShapeText(dims) + ", expected " + ShapeText(expected) + " (" + rule + ")");
  }
}

void WriteStringAttribute(hid_t object, const std::string& name, const std::string& value) {
  // Variable-length UTF-8, which h5py and pandas read as str.
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), H5T_VARIABLE);
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR));
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  Handle attr(
      Check(H5Acreate2(object, name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT),
            object, "", "create attribute " + name));
  const char* text = value.c_str();
  Check(H5Awrite(attr.id(), type.id(), &text), object, "", "write attribute " + name);
}

std::string ReadStringAttribute(hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) <= 0) Fail(object, "", "no attribute " + name);
  Handle attr(
      Check(H5Aopen(object, name.c_str(), H5P_DEFAULT), object, "", "open attribute " + name));
  Handle type(H5Aget_type(attr.id()));
  Handle space(H5Aget_space(attr.id()));
  if (H5Tget_class(type.id()) != H5T_STRING || H5Sget_simple_extent_npoints(space.id()) != 1) {
    Fail(object, "", "attribute " + name + " is not one string");
  }
  if (H5Tis_variable_str(type.id()) > 0) {
    char* text = nullptr;
    Handle mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem.id(), H5T_VARIABLE);
    H5Tset_cset(mem.id(), H5Tget_cset(type.id()));
    Check(H5Aread(attr.id(), mem.id(), &text), object, "", "read attribute " + name);
    std::string out = text ? text : "";
    H5free_memory(text);
    return out;
  }
  std::string out(H5Tget_size(type.id()), '\0');
  Check(H5Aread(attr.id(), type.id(), out.data()), object, "", "read attribute " + name);
  out.resize(out.find('\0') == std::string::npos ? out.size() : out.find('\0'));
  return out;
}

void RequireStringAttribute(hid_t object, const std::string& name, const std::string& expected) {
  const std::string value = ReadStringAttribute(object, name);
  if (value != expected) {
    Fail(object, "",
         "attribute " + name + " = \"" + value + "\", but this genu reads \"" + expected +
             "\" (written by another version of genu?)");
  }
}

std::string LibraryVersion() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

}  // namespace genu::h5
