// Receiving the rest of a multi-part ZeroMQ message, keeping a bounded number
// of its frames. ERCS messages are one frame (proto/PROTOCOL.md), ZAP
// requests seven and monitor events two, but a peer may send any number:
// every part is read (so that the next receive starts at a message
// boundary), and only the first kMaxKeptFrames are kept, so a hostile
// message of a million empty parts costs no memory.
//
// Thread safety: that of the socket (one thread at a time).
#pragma once

#include <cstddef>
#include <vector>

#include <zmq.hpp>

#include "common/status.h"

namespace ercs {

// The most frames of one message kept by ReceiveRestOfMessage.
inline constexpr size_t kMaxKeptFrames = 16;

// While `more` (a part of the message is still to come: the last part
// received had ZMQ_RCVMORE, or true to read a whole message), receives the
// next part, blocking (the parts of a message arrive together), and appends
// it to `frames` if `frames` holds fewer than kMaxKeptFrames; later parts are
// read and dropped. Retries calls a signal interrupted (proto/zmq_retry.h).
// IOError on any other socket error (ETERM: the context is closing).
[[nodiscard]] Status ReceiveRestOfMessage(zmq::socket_t& socket, bool more, std::vector<zmq::message_t>& frames);

}  // namespace ercs
