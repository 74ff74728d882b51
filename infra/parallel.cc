#include "infra/parallel.h"

#include <oneapi/tbb/version.h>

namespace genu {

std::string TbbVersion() { return TBB_VERSION_STRING; }

}  // namespace genu
