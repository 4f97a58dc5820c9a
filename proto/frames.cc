#include "proto/frames.h"

#include <string>
#include <utility>

#include "proto/zmq_retry.h"

namespace ercs {

Status ReceiveRestOfMessage(zmq::socket_t& socket, bool more, std::vector<zmq::message_t>& frames) {
  try {
    while (more) {
      zmq::message_t part;
      (void)RetryOnSignal([&] { return socket.recv(part, zmq::recv_flags::none); });
      more = part.more();
      if (frames.size() < kMaxKeptFrames) frames.push_back(std::move(part));
    }
  } catch (const zmq::error_t& e) {
    return Status::IOError(e.what());
  }
  return OkStatus();
}

}  // namespace ercs
