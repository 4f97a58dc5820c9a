// The command line of `ercs-worker serve`: flags into ServeOptions, key
// files read. main() then runs Serve (serve.h) and picks the exit code.
#pragma once

#include <optional>

#include "worker/serve.h"

namespace ercs {

// What the command line asks for: options to serve with, or (empty options)
// an exit code at once: 0 after --help, 2 for bad flags or bad or missing key
// files (--curve-server-key, --curve-secret-key), already reported on
// stdout/stderr. argv[0] == "serve".
struct ServeCommand {
  std::optional<ServeOptions> options;
  int exit_code = 0;
};
[[nodiscard]] ServeCommand ParseServeCommand(int argc, char** argv);

}  // namespace ercs
