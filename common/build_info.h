// Provenance of this build, recorded in every sweep row and printed by
// replay: the git revision the build was configured from. A function in one
// generated source (build_info.cc.in), not a compile definition, so that a
// new commit recompiles one file instead of every file of every library.
#pragma once

namespace ercs {

// `git rev-parse --short=12 HEAD` at configure time, or "unknown".
const char* GitRevision();

}  // namespace ercs
