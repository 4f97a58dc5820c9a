// A still picture of a replayed gait (issue 32): the animat seen from above
// at a few moments of its evaluation, drawn one over the other from light
// (start) to dark (end), with the head's path, the scene's boxes as grey
// footprints and a 1 m scale bar, as one self-contained SVG. For the
// report's gallery, where a page per experiment is too much to open.
// Pure: nothing here touches files. Thread-compatible.
#pragma once

#include <string>

#include "common/status.h"
#include "worker/gltf_export.h"

namespace ercs {

// `snapshots` moments, evenly spread over the frames (first and last
// included; at least 2). Errors as ExportGltf's for inconsistent frames.
[[nodiscard]] StatusOr<std::string> GaitStillSvg(const GltfReplay& replay, int snapshots = 4);

}  // namespace ercs
