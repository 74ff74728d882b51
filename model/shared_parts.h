// Immutable model parts shared between models: an implant's contact geometry (point clouds,
// fitted surfaces, hulls) is built once per distinct set of geometry parameters and reused by
// every model built from configurations that differ only elsewhere (placement, material,
// soft tissue, activity, solver): a sweep over surgical placement samples and fits its
// implant once. Thread-safe; concurrent requests for one key wait for the single build, and a
// build that fails gives every requester its error. Holds the most recent `capacity` parts
// so that memory stays bounded in a sweep over geometry.
#pragma once

#include <cstddef>
#include <functional>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "model/config.h"
#include "model/implant_geometry.h"

namespace genu {

class SharedParts {
 public:
  explicit SharedParts(std::size_t capacity = 16) : capacity_(capacity) {}

  using Geometry = std::shared_ptr<const ImplantGeometry>;
  Geometry Implant(const std::string& key, const std::function<ImplantGeometry()>& build);
  std::size_t builds() const { return builds_; }  // how many geometries were built

  // The key of the implant geometry a configuration describes: every implant.* key but the
  // placement and material ones, as text (string values with the file that set them, since a
  // relative STL path resolves against it).
  static std::string ImplantGeometryKey(const Config& config);

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::list<std::pair<std::string, std::shared_future<Geometry>>> entries_;  // most recent first
  std::size_t builds_ = 0;
};

}  // namespace genu
