// ZapHandler: the master's CURVE authenticator. It serves ZAP (RFC 27) on
// inproc://zeromq.zap.01 of a context: a CURVE client whose public key is
// allowed gets 200 (its Z85 key becomes the connection's User-Id), anything
// else 400. A refusal is logged to "ercs.zap" as one line naming the
// client's public key and address; repeats of one key are summarised at
// most once a minute, and at most 20 refusal lines are written per 10 s in
// all, so a reconnecting or hostile client cannot flood the log.
//
// Start it before binding the CURVE socket and destroy it after closing that
// socket: while it runs no unlisted key gets in. Without a handler libzmq
// would admit every key.
//
// Threads: created and destroyed by one owner thread; it serves requests
// on a thread of its own that owns only the ZAP socket. The counters may be
// read from any thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/rate_limiter.h"
#include "common/status.h"

namespace ercs {

class ZapHandler {
 public:
  // `allowed_z85`: the public keys to admit. Error if one is not a Z85 key
  // or the ZAP endpoint is taken (another handler in this context).
  [[nodiscard]] static StatusOr<std::unique_ptr<ZapHandler>> Start(zmq::context_t& context,
                                                                   const std::vector<std::string>& allowed_z85);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  int64_t accepted() const { return accepted_.load(); }
  int64_t refused() const { return refused_.load(); }

 private:
  // A ZAP reply: status code, status text, User-Id.
  struct Verdict {
    std::string status, text, user;
  };

  ZapHandler(zmq::socket_t socket, std::set<std::string> allowed);
  void Loop();
  // Reads one request (its first part is waiting) and answers it.
  void Serve();
  Verdict Judge(const std::vector<std::string>& frames);
  void LogRefusal(const std::string& key_z85, const std::string& address, std::string_view why);

  zmq::socket_t socket_;
  const std::set<std::string> allowed_;  // 32-byte binary keys
  const std::shared_ptr<spdlog::logger> log_;
  RateLimiter refusals_;  // ZAP thread only
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> accepted_{0};
  std::atomic<int64_t> refused_{0};
  std::thread thread_;
};

}  // namespace ercs
