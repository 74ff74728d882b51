// Thin RAII layer over the HDF5 C API: files, groups, chunked + compressed datasets with
// `units` and `description` attributes, string attributes. HDF5 is not thread-safe in
// Debian's build: only one thread may use these objects at a time (the sweep's writer).
#pragma once

#include <hdf5.h>

#include <span>
#include <string>
#include <vector>

namespace genu::h5 {

// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id);
  ~Handle();
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
};

enum class Mode { kCreate, kReadOnly, kReadWrite };

// Opens or creates a file; throws std::runtime_error naming the path on failure.
Handle OpenFile(const std::string& path, Mode mode);
// Flushes every buffer of an open file to the operating system; throws naming the file (and
// the system's reason, e.g. "No space left on device") when a write fails.
void FlushFile(hid_t file);

// Where an object is, for messages: "FILE: /group/name" (name below `parent` when given).
std::string Where(hid_t parent, const std::string& name = "");
// Throws std::runtime_error "FILE: /path: WHAT".
[[noreturn]] void Fail(hid_t parent, const std::string& name, const std::string& what);
// Throws "FILE: cannot WHAT /path" with the system's reason from HDF5's error stack when `status`
// is negative; returns it otherwise.
hid_t Check(hid_t status, hid_t parent, const std::string& name, const std::string& what);
// Opens group `path` below `parent`, creating it (and missing parents) when create is true.
Handle OpenGroup(hid_t parent, const std::string& path, bool create);
bool Exists(hid_t parent, const std::string& path);

// A 1-D double dataset, chunked and deflate-compressed, with units and description.
void WriteChannel(hid_t parent, const std::string& name, std::span<const double> values,
                  const std::string& units, const std::string& description);
std::vector<double> ReadChannel(hid_t parent, const std::string& name);

// Opens dataset `name` below parent; throws naming file and dataset when it is missing.
Handle OpenDataset(hid_t parent, const std::string& name);
// The dimensions of a dataset (empty for a scalar); throws naming file and dataset when missing.
std::vector<hsize_t> Shape(hid_t parent, const std::string& name);
// Checks dataset `name` against the dimensions `expected` before anything reads it; throws
// "FILE: /path: shape [12], expected [10] (RULE)" otherwise.
void RequireShape(hid_t parent, const std::string& name, const std::vector<hsize_t>& expected,
                  const std::string& rule);
std::string ShapeText(const std::vector<hsize_t>& dims);

void WriteStringAttribute(hid_t object, const std::string& name, const std::string& value);
std::string ReadStringAttribute(hid_t object, const std::string& name);
// Checks the string attribute `name` of `object` equals `expected`; throws naming the file, the
// attribute, its value and the value this build reads otherwise.
void RequireStringAttribute(hid_t object, const std::string& name, const std::string& expected);

// The HDF5 library version, e.g. "1.10.8".
std::string LibraryVersion();

}  // namespace genu::h5
