// The report's gaits: every experiment's best individual replayed by
// `ercs-worker replay` into DIR/gaits, a few child processes at a time.
//
//   gaits/experiment-<id>.job    its job file (proto/job_file.h): what the replay ran,
//                                replayable without the ledger (ercs-worker replay --job)
//   gaits/experiment-<id>.gltf   the animated glTF (standalone, any glTF viewer)
//   gaits/experiment-<id>.html   its viewer page (the replay inline, ~the glTF's size)
//   gaits/viewer.js              the three.js viewer, shared by every page
//   gaits/experiment-<id>.log    what the replay printed
//   gaits/experiment-<id>-panel-<p>-task-<t>-scenario-<n>.*  likewise, a panel's evaluation
//
// ercs-query never links Bullet: the replays run as child processes of the
// ercs-worker binary (by default the one beside this executable). Each
// replay is handed the job file of the individual the report shows, so a
// sweep still running cannot swap it, and the worker never opens the
// ledger. Not thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/status.h"
#include "db/replay_job.h"

namespace ercs {

// A held-out panel's evaluation of a champion (ercs-master panel): replayed
// with `--panel P --task T --scenario N` instead of --generation / --index.
struct PanelScenario {
  int64_t panel = 0;
  int task = 0;
  int scenario = -1;  // -1: the panel's nominal evaluation
};

// One gait to render: an experiment's best as the report saw it, or a
// panel's evaluation of its champion.
struct GaitRequest {
  int experiment = 0;
  int generation = 0;
  int index = 0;
  std::string label;  // for progress lines, e.g. "snake-1, level"
  std::optional<PanelScenario> panel;
};

struct GaitOptions {
  std::string worker_binary;  // empty: ercs-worker beside /proc/self/exe
  // The text of a request's job file (ercs-query job's), or why there is none.
  std::function<StatusOr<std::string>(const GaitRequest&)> job_file;
  int jobs = 0;               // replays at a time; <= 0: the CPUs this process may use
  std::ostream* progress = nullptr;  // one line per finished replay; null: quiet
};

enum class GaitCheck {
  kReproduced,     // the replay gave the stored fitness bit for bit
  kNotReproduced,  // DETERMINISM FAILURE: files written, fitness differs
  kFailed,         // the replay did not run or wrote no files
};

struct Gait {
  int experiment = 0;
  std::optional<PanelScenario> panel;  // as requested
  GaitCheck check = GaitCheck::kFailed;
  std::string page;     // relative to the report directory; empty if none was written
  std::string model;    // the .gltf, likewise
  std::string still;    // the top-view .svg (worker/gait_still.h), likewise
  std::string log;      // the replay's output, likewise
  std::string job;      // the job file it replayed, likewise
  std::string message;  // the DETERMINISM FAILURE line or the error; empty when reproduced
  double seconds = 0;   // wall time of the replay
};

struct GaitRun {
  std::vector<Gait> gaits;  // in the order of the requests
  std::string worker;       // the binary used
  std::string note;         // why no gait was rendered (no usable ercs-worker); empty if tried
  int not_reproduced = 0, failed = 0;
};

// Which stored job `r` of sweep `sweep` replays: the individual the report
// shows, or the panel's evaluation of the champion.
ReplayQuery ReplayQueryOf(const std::string& sweep, const GaitRequest& r);

// The ercs-worker beside this executable ("ercs-worker" if that cannot be told).
std::string DefaultWorkerBinary();

// Renders `requests` into `report_dir`/gaits (created if missing). Never
// fails as a whole: a worker that cannot run ends up in `note`, a replay
// that fails in its Gait.
GaitRun RenderGaits(const std::string& report_dir, const std::vector<GaitRequest>& requests,
                    const GaitOptions& options);

}  // namespace ercs
