// Retrying ZeroMQ calls that a signal interrupted.
//
// libzmq fails a send, recv or poll with EINTR when a signal (SIGINT,
// SIGTERM, a timer) arrives while it checks its command pipe. It does so
// before it takes or hands over a message, so calling again loses nothing.
// Letting the EINTR escape instead can leave a multipart message half sent
// or half read, or a job board batch open. Only the one blocking poll of a
// loop should return early on EINTR, so that the loop sees its stop flag.
//
// Header-only, like wire_codec.h: the worker uses it without ercs_master.
#pragma once

#include <cerrno>

#include <zmq.hpp>

namespace ercs {

// Calls `f` until it returns without a zmq EINTR; other errors propagate.
template <typename F>
decltype(auto) RetryOnSignal(F&& f) {
  for (;;) {
    try {
      return f();
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) throw;
    }
  }
}

}  // namespace ercs
