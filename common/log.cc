#include "common/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <mutex>

namespace ercs {

std::shared_ptr<spdlog::logger> Logger(const std::string& name) {
  // spdlog's registry is thread-safe, but get-then-create is not atomic.
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  if (auto existing = spdlog::get(name)) return existing;
  return spdlog::stderr_color_mt(name);
}

}  // namespace ercs
