// `ercs-worker replay`: re-simulates one stored evaluation of a sweep and
// writes what it did as an animated glTF plus a self-contained HTML viewer.
//
//   ercs-worker replay --job FILE [--fps F] [--viewer-script FILE] --out PATH
//   ercs-worker replay --db FILE --experiment ID [--generation G [--index I]]
//                      [--scenario N | --panel P --task T [--scenario N]]
//                      [--sweep NAME] [--query-binary EXE] [--fps F] ... --out PATH
//
// The job comes from a job file (proto/job_file.h), written by `ercs-query
// job` with the same selectors as --db takes; with --db the replay runs that
// command itself (the ercs-query beside this binary), so the worker never
// opens a ledger and never links SQLite. The job file holds the job exactly
// as the master sent it, which the replay runs through the serve path's own
// checks (PrepareJob), and the stored result, which the replay must
// reproduce bit for bit, or the command reports a DETERMINISM FAILURE (and
// still writes the files). docs/replay.md describes the files and the viewer.
//
// Lives in its own library (ercs_replay, linked into the ercs-worker binary)
// for its glTF and viewer dependencies: the simulation library ercs_sim stays
// free of them.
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
