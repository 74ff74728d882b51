#include "model/shared_parts.h"

#include <variant>

namespace genu {

SharedParts::Geometry SharedParts::Implant(const std::string& key,
                                           const std::function<ImplantGeometry()>& build) {
  std::promise<Geometry> promise;
  std::shared_future<Geometry> future;
  bool mine = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first == key) {
        entries_.splice(entries_.begin(), entries_, it);  // most recently used first
        future = it->second;
        break;
      }
    }
    if (!future.valid()) {
      mine = true;
      future = promise.get_future().share();
      entries_.emplace_front(key, future);
      if (entries_.size() > capacity_) entries_.pop_back();
      ++builds_;
    }
  }
  if (mine) {
    // Built outside the lock: other keys proceed, requesters of this key wait on the future.
    try {
      promise.set_value(std::make_shared<const ImplantGeometry>(build()));
    } catch (...) {
      promise.set_exception(std::current_exception());
    }
  }
  return future.get();
}

std::string SharedParts::ImplantGeometryKey(const Config& config) {
  std::string key;
  for (const auto& [path, entry] : config.entries()) {
    if (path.rfind("implant.", 0) != 0 || path.rfind("implant.placement.", 0) == 0 ||
        path.rfind("implant.material.", 0) == 0) {
      continue;
    }
    key += path + "=" + config.Text(path);
    // A relative file name resolves against the file that set it: that file is part of it.
    if (std::holds_alternative<std::string>(entry.value)) key += " @" + entry.source;
    key += "\n";
  }
  return key;
}

}  // namespace genu
