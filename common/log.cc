#include "common/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <cstdlib>
#include <mutex>

namespace ercs {
namespace {

bool ColourWanted() {
  const char* no_color = std::getenv("NO_COLOR");  // https://no-color.org: set and not empty
  return no_color == nullptr || no_color[0] == '\0';
}

}  // namespace

std::shared_ptr<spdlog::logger> StderrLogger(const std::string& name) {
  auto logger = ColourWanted() ? spdlog::stderr_color_mt(name) : spdlog::stderr_logger_mt(name);
  logger->set_pattern(kLogPattern);
  return logger;
}

std::shared_ptr<spdlog::logger> Logger(const std::string& name) {
  // spdlog's registry is thread-safe, but get-then-create is not atomic.
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  if (auto existing = spdlog::get(name)) return existing;
  return StderrLogger(name);
}

}  // namespace ercs
