// ercs-query: read-only reports over a ledger, for people and scripts.
//
//   ercs-query --db FILE [--sweep NAME] [--json] sweeps | experiments | best |
//              history EXPERIMENT | export [--csv] | stats |
//              job --experiment ID [--generation G [--index I]] [--scenario N]
//                  [--panel P --task T] [--out FILE]   (a job file: ercs-worker replay --job)
//              report --out DIR [--gnuplot EXE] [--no-gaits] [--worker-binary EXE] [--jobs N]
//
// Opens the ledger read-only (safe while a master is writing). Without
// --sweep the newest sweep is used. Exit status 0 on success, 2 on any error
// (bad arguments, missing file, unknown sweep or experiment), with the
// message on `err`. `report` (db/report.h) also exits 1 when the report was
// written but some of its gaits did not reproduce the stored fitness or
// failed to render (named on `err`, and in red on the page); its progress
// lines go to `err`.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace ercs {

// `args` are the command-line arguments without the program name.
int RunQuery(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ercs
