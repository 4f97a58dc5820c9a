#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/spine_controller.h"

namespace ercs {
namespace {

// Expected values computed by hand (Python, double precision) from Appendix D:
// counter += f * maxF / N / pi per tick; raise_i = R * mix * sin(counter + i*delay*pi/2);
// swing_i = S * (1 - mix) * cos(counter + i*delay*pi/2 + phase*2*pi); energy += f/100/N per motor.
TEST(SpineController, TargetsFollowTheTickFormula) {
  SpineController spine(2, ControllerSettings{});
  std::vector<JointTarget> out(2);
  const SpineGenes genes{0.5, 0.25, 0.3, 0.5};
  for (int t = 0; t < 3; ++t) spine.Tick(genes, out);
  EXPECT_NEAR(spine.counter(), 0.238732414637843, 1e-15);
  EXPECT_NEAR(out[0].raise_deg, 3.5470677298682265, 1e-12);
  EXPECT_NEAR(out[0].swing_deg, -4.965894821815514, 1e-12);
  EXPECT_NEAR(out[1].raise_deg, 12.813938257800041, 1e-12);
  EXPECT_NEAR(out[1].swing_deg, -17.93951356092006, 1e-12);
  EXPECT_DOUBLE_EQ(out[0].force, 20);
  EXPECT_DOUBLE_EQ(out[1].force, 20);
  EXPECT_NEAR(spine.energy_used(), 0.015, 1e-15);
}

TEST(SpineController, ZeroFrequencyGivesNoDriveForce) {
  SpineController spine(3, ControllerSettings{});
  std::vector<JointTarget> out(3);
  spine.Tick(SpineGenes{0, 0.1, 0.5, 0.2}, out);
  for (const JointTarget& t : out) EXPECT_EQ(t.force, 0);
  EXPECT_EQ(spine.counter(), 0);
  EXPECT_EQ(spine.energy_used(), 0);
}

TEST(SpineController, MinusOneFrequencyResetsTheCounterAndGenes) {
  SpineController spine(1, ControllerSettings{});
  std::vector<JointTarget> out(1);
  spine.Tick(SpineGenes{1, 0, 1, 0}, out);
  spine.Tick(SpineGenes{-1, 0.7, 0.7, 0.7}, out);
  EXPECT_DOUBLE_EQ(spine.counter(), M_PI / 2);
  // Genes zeroed: mix 0 so raise is 0 and swing is S * cos(pi/2).
  EXPECT_DOUBLE_EQ(out[0].raise_deg, 0);
  EXPECT_NEAR(out[0].swing_deg, 0, 1e-12);
  EXPECT_DOUBLE_EQ(out[0].force, 20);
}

TEST(SpineController, MixSelectsRaiseOrSwing) {
  SpineController spine(1, ControllerSettings{});
  std::vector<JointTarget> out(1);
  spine.Tick(SpineGenes{1, 0, 1.0, 0}, out);
  EXPECT_EQ(out[0].swing_deg, 0);
  EXPECT_NE(out[0].raise_deg, 0);
  SpineController other(1, ControllerSettings{});
  other.Tick(SpineGenes{1, 0, 0.0, 0}, out);
  EXPECT_EQ(out[0].raise_deg, 0);
  EXPECT_NE(out[0].swing_deg, 0);
}

TEST(SpineController, AmplitudesComeFromTheSettings) {
  ControllerSettings s;
  s.raise_amount = 10;
  s.swing_amount = 4;
  SpineController spine(1, s);
  std::vector<JointTarget> out(1);
  double max_raise = 0, max_swing = 0;
  for (int t = 0; t < 200; ++t) {
    spine.Tick(SpineGenes{1, 0.3, 0.5, 0}, out);
    max_raise = std::max(max_raise, std::abs(out[0].raise_deg));
    max_swing = std::max(max_swing, std::abs(out[0].swing_deg));
  }
  EXPECT_LE(max_raise, 5.0 + 1e-12);
  EXPECT_GT(max_raise, 4.9);
  EXPECT_LE(max_swing, 2.0 + 1e-12);
  EXPECT_GT(max_swing, 1.9);
}

}  // namespace
}  // namespace ercs
