// Logger: the one place named spdlog loggers are made ("ercs.broker",
// "ercs.worker", ...). Thread-safe; the first call for a name creates a
// stderr logger (in colour unless NO_COLOR is set), later calls (from any
// thread) return the same one.
#pragma once

#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace ercs {

// The one line format of every ERCS process, master and worker alike:
// "HH:MM:SS.mmm level logger: message" (the logger names the part speaking,
// e.g. "ercs-master", "ercs.broker", "ercs.worker", so that the lines of
// local workers interleaved with the master's stay apart).
inline constexpr const char* kLogPattern = "%H:%M:%S.%e %^%l%$ %n: %v";

std::shared_ptr<spdlog::logger> Logger(const std::string& name);

// A new stderr logger `name`: in colour unless NO_COLOR is set (no-color.org).
std::shared_ptr<spdlog::logger> StderrLogger(const std::string& name);

}  // namespace ercs
