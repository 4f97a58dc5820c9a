// What a worker runs: the one definition of the simulation's limits, used by
// the worker before it evaluates a job and by the sweep-file parser, so that
// `ercs-master check` and `run` refuse up front what every worker would
// refuse (issue 29: a sweep that cannot succeed never starts).
#pragma once

#include "common/spine_controller.h"
#include "common/status.h"
#include "common/task.h"

namespace ercs {

inline constexpr double kMaxPhysicsHz = 100000;
inline constexpr double kMaxDurationS = 3600;     // one evaluation's simulated seconds
inline constexpr int kMaxSolverIterations = 1000;

// What Evaluate needs of the physics: positive finite rates, physics_hz an
// integer multiple of control_hz, 1..kMaxSolverIterations iterations, at
// most kMaxDurationS per evaluation, a known drive with a sane spring. The
// error names the field ("physics_hz (100) is not a multiple of control_hz (30)").
Status CheckSimulationSettings(const SimulationSettings& s);

// The ranges a worker accepts for every field of a job's settings, then
// CheckSimulationSettings. The error names the field as
// "simulation.locomotion_seconds is 4000, outside [0.001, 3600]".
Status CheckJobSettings(const SimulationSettings& s, const ControllerSettings& c);

}  // namespace ercs
