#include <gtest/gtest.h>

#include <cmath>

#include "common/task.h"

namespace ercs {
namespace {

TEST(Task, ParsesNamesAndIndices) {
  EXPECT_EQ(*ParseTask("rough"), Task::kRough);
  EXPECT_EQ(*ParseTask("3"), Task::kWeighted);
  EXPECT_EQ(TaskName(Task::kUnlevel), "unlevel");
  for (int i = 0; i < kNumTasks; ++i) EXPECT_EQ(*ParseTask(TaskName(static_cast<Task>(i))), static_cast<Task>(i));
}

TEST(Task, RejectsUnknownTaskNamingIt) {
  EXPECT_EQ(ParseTask("6").status().message(),
            "unknown task '6' (expected 0..5 or level, rotation, slippery, weighted, unlevel, rough)");
  EXPECT_FALSE(ParseTask("").ok());
  EXPECT_FALSE(ParseTask("1x").ok());
}

TEST(Task, ScenesFollowTheReport) {
  SimulationSettings s;
  for (int i = 0; i < kNumTasks; ++i) {
    const Task t = static_cast<Task>(i);
    TaskScene scene = SceneForTask(t, s);
    ASSERT_EQ(scene.probe_positions.size(), 4u);
    for (const auto& p : scene.probe_positions) EXPECT_NEAR(std::hypot(p.x(), p.y()), 10, 1e-12);
    EXPECT_EQ(scene.duration_s, t == Task::kRotation ? 5 : 15);
    EXPECT_EQ(scene.ground_friction, t == Task::kSlippery ? 0.1 : 0.5);
    EXPECT_EQ(scene.weighted, t == Task::kWeighted);
  }
  EXPECT_EQ(SceneForTask(Task::kRough, s).boxes.size(), SceneForTask(Task::kLevel, s).boxes.size() + 9);
  EXPECT_EQ(SceneForTask(Task::kUnlevel, s).boxes.size(), SceneForTask(Task::kLevel, s).boxes.size() + 4);
}

TEST(Task, UnlevelRampsRiseTenDegreesOutwards) {
  SimulationSettings s;
  TaskScene scene = SceneForTask(Task::kUnlevel, s);
  int ramps = 0;
  for (const SceneBox& b : scene.boxes) {
    if (b.rotation.isApprox(Eigen::Quaterniond::Identity())) continue;
    ++ramps;
    const Eigen::Vector3d along = b.rotation * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d out(b.center.x(), b.center.y(), 0);
    EXPECT_NEAR(std::asin(along.z()) * 180 / M_PI, 10, 1e-9);
    EXPECT_GT(along.dot(out.normalized()), 0.98);
    // The inner edge of the top face meets the ground at 1.5 m.
    const Eigen::Vector3d up = b.rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d inner_top = b.center - b.half_extents.x() * along + b.half_extents.z() * up;
    EXPECT_NEAR(inner_top.z(), 0, 1e-9);
    EXPECT_NEAR(std::hypot(inner_top.x(), inner_top.y()), 1.5, 1e-9);
  }
  EXPECT_EQ(ramps, 4);
}

}  // namespace
}  // namespace ercs
