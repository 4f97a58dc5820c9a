// Logger: the one place named spdlog loggers are made ("ercs.broker",
// "ercs.worker", ...). Thread-safe; the first call for a name creates a
// stderr logger (in colour unless NO_COLOR is set), later calls (from any
// thread) return the same one.
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace ercs {

std::shared_ptr<spdlog::logger> Logger(const std::string& name);

// A new stderr logger `name`: in colour unless NO_COLOR is set (no-color.org).
std::shared_ptr<spdlog::logger> StderrLogger(const std::string& name);

}  // namespace ercs
