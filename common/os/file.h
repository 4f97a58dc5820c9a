// Whole-file reads for the edges of the program (sweep files, morphology
// files, keys). Errors name the path: NotFound when it does not exist,
// InvalidArgument when it is not a regular file, IOError otherwise.
#pragma once

#include <string>

#include "common/status.h"

namespace ercs {

StatusOr<std::string> ReadFile(const std::string& path);

}  // namespace ercs
