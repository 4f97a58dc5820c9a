// `ercs-worker replay`: re-simulates one stored individual of a sweep and
// writes what it did as an animated glTF plus a self-contained HTML viewer.
//
//   ercs-worker replay --db FILE --experiment ID [--generation G [--index I]]
//                      [--scenario N | --panel P --task T [--scenario N]]
//                      [--sweep NAME] [--fps F] [--viewer-script FILE] --out PATH
//
// --scenario N: a robust sweep's training scenario N of the individual;
// --panel P --task T: panel P's evaluation of the champion on task T (its
// held-out scenario N, or without --scenario its nominal evaluation).
//
// Everything comes from the ledger, opened read-only (safe while a master
// runs): the experiment's canonical morphology text and task, the sweep's
// settings (config_text, parsed as the master parsed it), the job's genes and
// its seed (common/job_seed.h). The replay must reproduce the stored fitness
// bit for bit, or the command reports a DETERMINISM FAILURE (and still writes
// the files). docs/replay.md describes the files and the viewer.
//
// Lives in its own library (ercs_replay, linked into the ercs-worker binary)
// because it reads SQLite: the simulation library ercs_sim stays free of it.
#pragma once

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace ercs {

// Exit statuses of the replay command.
inline constexpr int kReplayOk = 0;
inline constexpr int kReplayNotReproduced = 1;  // files written, but fitness differs
inline constexpr int kReplayBadInput = 2;       // bad flags, unknown ids, unwritable output

// args[0] is "replay", the rest its flags. Progress and the two fitness values
// (printed with %.17g) go to `out`; errors, one line each, to `err`.
int RunReplayCommand(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// The bundled viewer (viewer/, built by CMake with npm): the page template,
// with the data marker "@@ERCS_REPLAY_DATA@@" where the replay goes and the
// script marker "<!--ERCS_VIEWER_SCRIPT-->" where the script goes (inline, or
// a <script src> to a shared copy: --viewer-script), and the script itself.
// Both empty when this build has no viewer (ERCS_BUILD_VIEWER=OFF or no npm).
std::string_view ReplayViewerTemplate();
std::string_view ReplayViewerScript();

}  // namespace ercs
