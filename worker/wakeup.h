// Wakeup: an eventfd that other threads write to make the serve loop's poll
// return at once (an evaluation thread after each outcome, the signal
// handler on SIGTERM/SIGINT). Notify() and Drain() are safe from any thread;
// Notify() is async-signal-safe (one write), so a handler may call it
// through the raw fd().
#pragma once

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

#include "common/os/unique_fd.h"
#include "common/status.h"

namespace ercs {

class Wakeup {
 public:
  // Error (IOError): no eventfd could be made.
  static StatusOr<Wakeup> Create() {
    UniqueFd fd(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
    if (!fd.valid()) return Status::IOError(std::string("eventfd: ") + std::strerror(errno));
    return Wakeup(std::move(fd));
  }

  // The descriptor to poll for POLLIN. Owned by this object.
  int fd() const { return fd_.get(); }
  void Notify() const { Notify(fd_.get()); }
  // Consumes every notification so far.
  void Drain() const {
    uint64_t value;
    (void)!read(fd_.get(), &value, sizeof(value));
  }
  // For signal handlers, which may hold only the raw descriptor.
  static void Notify(int fd) {
    const uint64_t one = 1;
    (void)!write(fd, &one, sizeof(one));
  }

 private:
  explicit Wakeup(UniqueFd fd) : fd_(std::move(fd)) {}
  UniqueFd fd_;
};

}  // namespace ercs
