// The `describe` and `eval` commands of ercs-worker, as library functions so
// that tests drive them without starting a process.
//
// Both print exactly one JSON object on `out` and return 0, or print exactly
// one line naming the problem on `err`, leave `out` untouched and return 2.
// They read morphology files (the worker is an edge of the system); nothing
// else touches the outside world. Thread-compatible.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "common/morphology.h"
#include "common/status.h"

namespace ercs {

inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;

// A built-in name ("snake-0") gives the shipped graph; anything else is read
// as a file path and parsed with the path as the error source.
StatusOr<MorphologyGraph> ResolveMorphology(const std::string& name_or_path);

// args[0] is the command ("describe" or "eval"), the rest its flags:
//   describe --morphology NAME|PATH
//     -> {"name","parts","joints","spines","length","genes"}
//   eval --morphology NAME|PATH --task 0..5|NAME --genes g1,g2,... [--seed N]
//        [--physics-hz F] [--control-hz F] [--solver-iterations N] [--duration S]
//     -> {"fitness","valid","energy","steps","wall_s"[,"invalid_reason"]}
// Doubles are printed with round-trip precision.
int RunWorkerCommand(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ercs
