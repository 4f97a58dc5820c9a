// The glTF exporter on synthetic recordings: what it checks, what it writes.
#include "worker/gltf_export.h"
#include "worker/gait_still.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <bit>
#include <cstdint>

#include "common/body_plan.h"
#include "common/task.h"
#include "worker/evaluate.h"
#include "worker/worker_cli.h"

namespace ercs {
namespace {

BodyPlan Snake() {
  auto graph = ResolveMorphology("snake-1");
  EXPECT_TRUE(graph.ok());
  auto plan = BuildBodyPlan(*graph);
  EXPECT_TRUE(plan.ok());
  return *plan;
}

// `n` frames at 60 Hz: every part at its plan position, sliding along x.
std::vector<Frame> Slide(const BodyPlan& plan, int n, bool weight) {
  std::vector<Frame> frames;
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.t = i / 60.0;
    for (const Part& p : plan.parts) {
      f.positions.push_back(p.Center() + Eigen::Vector3d(0.1 * i, 0, 0));
      f.rotations.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * i, Eigen::Vector3d::UnitZ())));
    }
    if (weight) f.weight_position = Eigen::Vector3d(-2, 0, 0.2);
    frames.push_back(std::move(f));
  }
  return frames;
}

TEST(GltfExport, SubsampleKeepsFirstAndLastFrameAtTheRequestedRate) {
  const BodyPlan plan = Snake();
  const std::vector<Frame> frames = Slide(plan, 61, false);  // 0 .. 1 s
  const std::vector<Frame> kept = SubsampleFrames(frames, 30);
  ASSERT_EQ(kept.size(), 31u);
  EXPECT_EQ(kept.front().t, 0.0);
  EXPECT_EQ(kept.back().t, 1.0);
  EXPECT_EQ(SubsampleFrames(frames, 0).size(), 61u);
  EXPECT_EQ(SubsampleFrames(frames, 1000).size(), 61u);
}

TEST(GltfExport, RejectsAFrameWithTheWrongNumberOfPoses) {
  const BodyPlan plan = Snake();
  const TaskScene scene = SceneForTask(Task::kLevel, {});
  GltfReplay replay{&plan, &scene, Slide(plan, 3, false), "t"};
  replay.frames[1].positions.pop_back();
  auto out = ExportGltf(replay, GltfFormat::kGltf);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().message(), "glTF export: frame 1 has " + std::to_string(plan.parts.size() - 1) +
                                        " poses, the plan " + std::to_string(plan.parts.size()) + " parts");
}

TEST(GltfExport, RejectsTimesThatDoNotIncrease) {
  const BodyPlan plan = Snake();
  const TaskScene scene = SceneForTask(Task::kLevel, {});
  GltfReplay replay{&plan, &scene, Slide(plan, 3, false), "t"};
  replay.frames[2].t = replay.frames[1].t;
  auto out = ExportGltf(replay, GltfFormat::kGltf);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().message(), "glTF export: frame times are not strictly increasing at frame 2");
}

TEST(GltfExport, RejectsAWeightedSceneWithoutWeightPoses) {
  const BodyPlan plan = Snake();
  const TaskScene scene = SceneForTask(Task::kWeighted, {});
  GltfReplay replay{&plan, &scene, Slide(plan, 3, false), "t"};
  auto out = ExportGltf(replay, GltfFormat::kGlb);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().message(), "glTF export: frame 0 has no weight pose");
}

TEST(GltfExport, GlbRoundTripsThroughTinygltf) {
  const BodyPlan plan = Snake();
  const TaskScene scene = SceneForTask(Task::kUnlevel, {});
  GltfReplay replay{&plan, &scene, Slide(plan, 10, false), "round trip"};
  auto bytes = ExportGltf(replay, GltfFormat::kGlb);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(bytes->substr(0, 4), "glTF");

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string error, warning;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&model, &error, &warning,
                                          reinterpret_cast<const unsigned char*>(bytes->data()),
                                          static_cast<unsigned int>(bytes->size())))
      << error;
  // root + ground + parts + the four probes, four walls, four ramps and the
  // four plateaus at their tops (drawn as ramp)
  EXPECT_EQ(model.nodes.size(), 2 + plan.parts.size() + 16);
  EXPECT_EQ(model.nodes[0].children.size(), model.nodes.size() - 1);
  int ramps = 0;
  for (const tinygltf::Node& n : model.nodes)
    ramps += n.extras.Has("kind") && n.extras.Get("kind").Get<std::string>() == "ramp";
  EXPECT_EQ(ramps, 8);
  ASSERT_EQ(model.animations.size(), 1u);
  EXPECT_EQ(model.animations[0].samplers.size(), 2 * plan.parts.size());
  EXPECT_EQ(model.accessors[model.animations[0].samplers[0].input].count, 10u);
  EXPECT_EQ(model.scenes[0].name, "round trip");
}

// The recording the replay relies on (worker/evaluate.h Frame).
EvaluationInput ShortRun(const BodyPlan& plan, Task task) {
  EvaluationInput input;
  input.plan = &plan;
  input.task = task;
  input.genes.assign(plan.GeneCount(), 0.6);
  input.simulation.locomotion_seconds = 0.5;
  return input;
}

// The still (worker/gait_still.h): one polygon per part per moment, the
// head's path through every frame, the scene's footprints, a scale bar;
// inconsistent frames are refused.
TEST(GaitStill, DrawsEveryPartAtEachMomentAndTheHeadsPath) {
  const BodyPlan plan = Snake();
  const TaskScene scene = SceneForTask(Task::kLevel, {});
  GltfReplay replay{&plan, &scene, Slide(plan, 61, false), "snake-1 <level>"};
  auto svg = GaitStillSvg(replay, 4);
  ASSERT_TRUE(svg.ok()) << svg.status().message();
  auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t at = svg->find(what); at != std::string::npos; at = svg->find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("stroke=\"#234\""), 4 * plan.parts.size());  // the animat at 4 moments
  EXPECT_EQ(count("fill=\"#d8d8d0\""), scene.boxes.size());   // the scene's boxes
  EXPECT_EQ(count("<polyline "), 1u);
  const size_t path = svg->find("<polyline points=\"");
  const size_t end = svg->find('"', path + 18);
  EXPECT_EQ(std::count(svg->begin() + path, svg->begin() + end, ','), 61);  // a point per frame
  EXPECT_NE(svg->find(">1 m</text>"), std::string::npos);
  EXPECT_NE(svg->find("snake-1 &lt;level&gt;"), std::string::npos);  // the title is escaped
  EXPECT_NE(svg->find("t = 0 to 1 s"), std::string::npos);
  replay.frames[7].rotations.pop_back();
  EXPECT_FALSE(GaitStillSvg(replay).ok());
}

TEST(EvaluateFrames, WeightPoseIsRecordedOnlyOnTheWeightedTask) {
  const BodyPlan plan = Snake();
  for (Task task : {Task::kLevel, Task::kWeighted}) {
    std::vector<Frame> frames;
    Evaluate(ShortRun(plan, task), [&](const Frame& f) { frames.push_back(f); });
    ASSERT_EQ(frames.size(), 31u);  // t = 0 and 30 ticks at 60 Hz
    for (const Frame& f : frames) EXPECT_EQ(f.weight_position.has_value(), task == Task::kWeighted);
    if (task == Task::kWeighted) {
      // it rests on the ground behind the tail, an upright unit quaternion
      EXPECT_NEAR(frames.back().weight_position->z(), 0.5 * SimulationSettings{}.weight_edge, 0.05);
      EXPECT_NEAR(frames.back().weight_rotation.norm(), 1.0, 1e-6);  // Bullet single precision
    }
  }
}

TEST(EvaluateFrames, RecordingDoesNotChangeTheFitness) {
  const BodyPlan plan = Snake();
  for (Task task : {Task::kLevel, Task::kWeighted}) {
    const EvaluationResult plain = Evaluate(ShortRun(plan, task));
    int frames = 0;
    const EvaluationResult watched = Evaluate(ShortRun(plan, task), [&](const Frame&) { ++frames; });
    EXPECT_GT(frames, 0);
    EXPECT_EQ(std::bit_cast<uint64_t>(plain.fitness), std::bit_cast<uint64_t>(watched.fitness));
  }
}

}  // namespace
}  // namespace ercs
