// Animated glTF 2.0 of one evaluation: the animat's parts as boxes moving as
// recorded (Frame, worker/evaluate.h), in the static scene of its task.
//
// Layout of the file (what tests and the viewer rely on):
//   node 0 "ercs": the root; its rotation turns ERCS's Z-up world into glTF's
//     Y-up, and every other node is its child, in ERCS world coordinates (m);
//   "ground": a flat square under the scene (visual only);
//   "part i", one per body-plan part, a box of length x thickness x thickness
//     (local X along the part), animated;
//   "weight": task 3's cube, animated (only when the scene is weighted);
//   "box i": TaskScene::boxes[i], static, extras.kind = probe|wall|ramp|block.
//   One animation "replay": a translation and a rotation sampler (LINEAR) per
//   animated node, in that order, parts first, all sharing one time accessor.
// Pure apart from memory: nothing here touches files. Thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "common/body_plan.h"
#include "common/status.h"
#include "common/task.h"
#include "worker/evaluate.h"

namespace ercs {

enum class GltfFormat {
  kGltf,  // JSON text, the buffer embedded as a base64 data URI
  kGlb,   // binary glTF: JSON chunk + BIN chunk
};

struct GltfReplay {
  const BodyPlan* plan = nullptr;    // must outlive the call
  const TaskScene* scene = nullptr;  // must outlive the call
  // Strictly increasing t, at least one frame, one pose per part each; with
  // scene->weighted every frame has a weight_position.
  std::vector<Frame> frames;
  std::string title;  // the scene's name, and asset.extras.title
};

// Keeps every frame whose time reaches the next multiple of 1/fps (the first
// and the last frame always); fps <= 0 keeps them all.
std::vector<Frame> SubsampleFrames(const std::vector<Frame>& frames, double fps);

// The glTF file's bytes, or an error naming what is inconsistent (a frame
// with the wrong number of poses, times not increasing, ...).
[[nodiscard]] StatusOr<std::string> ExportGltf(const GltfReplay& replay, GltfFormat format);

}  // namespace ercs
