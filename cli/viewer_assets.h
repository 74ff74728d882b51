// The viewer's page and bundle (viewer/dist, built by viewer/build.mjs from npm packages),
// compiled into genu by cmake/GenuViewerAssetsScript.cmake when they were built before CMake
// ran; empty otherwise (docs/viewer.md).
#pragma once

#include <string>
#include <vector>

namespace genu::cli {

struct ViewerAsset {
  std::string name;  // e.g. "index.html", "viewer.js"
  std::string text;
};

const std::vector<ViewerAsset>& ViewerAssets();

}  // namespace genu::cli
