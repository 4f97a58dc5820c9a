// Logger: the one place named spdlog loggers are made ("ercs.broker",
// "ercs.worker", ...). Thread-safe; the first call for a name creates a
// colour stderr logger, later calls (from any thread) return the same one.
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace ercs {

std::shared_ptr<spdlog::logger> Logger(const std::string& name);

}  // namespace ercs
