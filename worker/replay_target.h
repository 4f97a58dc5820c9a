// Internals of `ercs-worker replay` (worker/replay.h): its flags and what it
// replays, read from the ledger (LoadTarget). Shared by replay.cc and
// replay_target.cc only. Errors of bad input are thrown as BadInput and turned
// into exit status 2 by RunReplayCommand; nothing else throws it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "common/perturbation.h"
#include "common/status.h"
#include "common/sweep_config.h"
#include "db/ledger.h"

namespace ercs::replay {

struct ReplayFlags {
  std::string db;
  std::string sweep;  // empty: the ledger's only sweep
  int experiment = -1;
  std::optional<int> generation;
  std::optional<int> index;
  std::optional<int> scenario;  // a robust sweep's training scenario (default 0), or a panel's
  std::optional<int64_t> panel;  // a held-out panel's evaluation of the champion (ercs-master panel)
  std::string task;              // with --panel: the task scored (name or number)
  double fps = 30;
  std::string out;
  std::string viewer_script;  // empty: the page carries its own copy of the viewer
};

// A bad-input error: the message is the whole line after "ercs-worker replay: ".
struct BadInput {
  std::string message;
};

template <typename T>
T Unwrap(StatusOr<T> value, const std::string& what) {
  if (!value.ok()) throw BadInput{what + ": " + value.status().message()};
  return std::move(value).value();
}

// Everything the replay needs, read from the ledger.
struct Target {
  SweepRecord sweep;
  SweepConfig config;
  ExperimentRecord experiment;
  IndividualRecord individual;
  JobRecord job;
  EvaluationRecord stored;
  std::optional<ScenarioDraw> draw;  // the scenario's perturbation, for a scenario job
  std::optional<PanelRecord> panel;  // the panel, for a panel's evaluation (--panel)
};

// The sweep, experiment, individual, job and stored result that `f` names.
// Throws BadInput naming what is missing.
Target LoadTarget(Ledger& ledger, const ReplayFlags& f);

// The key JobSeed was given for the target's job: the experiment's seed key,
// for training and panel jobs alike (master/sweep_board.cc and
// master/panel_board.cc MakeJob).
uint64_t TargetSeedKey(const Target& t);

}  // namespace ercs::replay
