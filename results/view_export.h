// (result file's run) => the data the browser viewer draws (`genu view`, docs/viewer.md)
//
// For every written sample: the bodies' poses, the ligament bundles' end points (from their
// attachments in the body frames), every muscle fibre's path over its wrap cylinder, and the
// articular contact patches. None of these is stored per sample in a result file, so they are
// recomputed from the stored coordinates (CoordinatesAtSample) with the engine's own stages:
// the kinematics, FibrePath (engine/muscle_path.h) and the contact kernel (ComputeContacts),
// at zero velocity, so a patch's pressure is the elastic part K d of the foundation law (the
// damping term needs the velocities, which are not stored). The component meshes come from
// ComponentMeshes (results/geometry_export.h) at half the CAD export's resolution.
//
// The output is one JSON object per run; large numeric arrays are base64 of little-endian
// typed arrays (Float32 meshes, Uint16 patch indices and pressures) to keep the page's files
// small and quick to parse.
#pragma once

#include <ostream>
#include <string>

#include <vector>

#include "results/run_file.h"

namespace genu {

struct ViewExportOptions {
  int max_samples = 2000;   // more samples are thinned by a constant stride
  double coarsening = 2.0;  // mesh resolution relative to `genu export-geometry`
};

// Sizes of what was written, for messages and tests.
struct ViewExportSummary {
  int samples = 0, triangles = 0, patch_points = 0;
};

// Writes run `run` (completed or not: the status and reason travel with it) as a JSON object
// to `out`. Throws std::runtime_error naming the channel or setting that is missing.
ViewExportSummary WriteRunView(const RunRecord& run, const std::string& label,
                               const ViewExportOptions& options, std::ostream& out);

// Base64 of raw bytes (the page's meshes and clouds; JSON text: infra/quoting.h).
std::string Base64(const void* data, size_t bytes);

}  // namespace genu
