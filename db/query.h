// ercs-query: read-only reports over a ledger, for people and scripts.
//
//   ercs-query --db FILE [--sweep NAME] [--json] sweeps | experiments | best |
//              history EXPERIMENT | export [--csv] | stats
//
// Opens the ledger read-only (safe while a master is writing). Without
// --sweep the newest sweep is used. Exit status 0 on success, 2 on any error
// (bad arguments, missing file, unknown sweep or experiment), with the
// message on `err`.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace ercs {

// `args` are the command-line arguments without the program name.
int RunQuery(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ercs
