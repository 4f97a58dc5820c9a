#include "worker/serve.h"

#include <unistd.h>

#include <csignal>
#include <memory>
#include <utility>

#include "worker/master_connection.h"
#include "worker/serve_loop.h"
#include "worker/wakeup.h"

namespace ercs {
namespace {

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

// Signal handlers may only touch these: the flag, and the eventfd of the
// running Serve (-1 when none), whose write is async-signal-safe.
std::atomic<bool> g_signalled{false};
std::atomic<int> g_wake_fd{-1};

void OnSignal(int) {
  g_signalled.store(true);
  const int fd = g_wake_fd.load();
  if (fd >= 0) Wakeup::Notify(fd);
}

}  // namespace

ServeOutcome Serve(const ServeOptions& options, const std::atomic<bool>& stop, const Clock& clock) {
  StatusOr<Wakeup> made = Wakeup::Create();
  if (!made.ok()) return {made.status(), false};
  // shared with the evaluation threads, which may outlive this call
  auto wakeup = std::make_shared<const Wakeup>(std::move(made).value());
  StatusOr<CurveClientKeys> curve = MakeCurveClientKeys(options.curve_server_key, options.curve_secret_key);
  if (!curve.ok()) return {curve.status(), false};

  g_wake_fd.store(wakeup->fd());
  ServeOutcome outcome;
  {
    ServeLoop loop(options, std::move(curve).value(), stop, clock, wakeup, HostName());
    outcome = loop.Run();
  }
  g_wake_fd.store(-1);
  return outcome;
}

const std::atomic<bool>& InstallStopSignalHandlers() {
  // the handlers only set a flag and wake the loop
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);
  return g_signalled;
}

}  // namespace ercs
