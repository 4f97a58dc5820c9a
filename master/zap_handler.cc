#include "master/zap_handler.h"

#include <cerrno>
#include <chrono>
#include <utility>

#include "common/log.h"
#include "proto/curve_keys.h"
#include "proto/frames.h"
#include "proto/zmq_retry.h"

namespace ercs {
namespace {

constexpr char kZapEndpoint[] = "inproc://zeromq.zap.01";
constexpr auto kPollPeriod = std::chrono::milliseconds(50);

// One line per key per minute, at most 20 per 10 s in all.
constexpr RateLimitPolicy kRefusalPolicy{/*per_key_window_s=*/60, /*per_key_limit=*/1,
                                         /*total_window_s=*/10, /*total_limit=*/20, /*max_keys=*/1000};

double SteadySeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace

StatusOr<std::unique_ptr<ZapHandler>> ZapHandler::Start(zmq::context_t& context,
                                                        const std::vector<std::string>& allowed_z85) {
  std::set<std::string> allowed;
  for (const std::string& key : allowed_z85) {
    std::string raw = Z85DecodeKey(key);
    if (raw.empty()) return Status::InvalidArgument("allowed CURVE key is not a 40-character Z85 key");
    allowed.insert(std::move(raw));
  }
  zmq::socket_t socket;
  try {
    socket = zmq::socket_t(context, zmq::socket_type::rep);
    socket.set(zmq::sockopt::linger, 0);
    socket.bind(kZapEndpoint);
  } catch (const zmq::error_t& e) {
    return Status::InvalidArgument(std::string("cannot start the CURVE authenticator (ZAP): ") + e.what());
  }
  return std::unique_ptr<ZapHandler>(new ZapHandler(std::move(socket), std::move(allowed)));
}

// The logger is made here, on the owner's thread, before the ZAP thread logs.
ZapHandler::ZapHandler(zmq::socket_t socket, std::set<std::string> allowed)
    : socket_(std::move(socket)), allowed_(std::move(allowed)), log_(Logger("ercs.zap")), refusals_(kRefusalPolicy) {
  thread_ = std::thread([this] { Loop(); });
}

ZapHandler::~ZapHandler() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void ZapHandler::Loop() {
  while (!stop_.load()) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, kPollPeriod);
      if (item.revents & ZMQ_POLLIN) Serve();
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // only the poll: the rest retries
      if (e.num() == ETERM) break;
      log_->error("CURVE authenticator: {}", e.what());
      std::this_thread::sleep_for(kPollPeriod);
    }
  }
  socket_.close();
}

void ZapHandler::Serve() {
  // a whole request: version, request id, domain, address, identity,
  // mechanism, credentials...
  std::vector<zmq::message_t> parts;
  if (Status s = ReceiveRestOfMessage(socket_, /*more=*/true, parts); !s.ok()) {
    log_->error("CURVE authenticator: {}", s.message());
    return;
  }
  std::vector<std::string> frames;
  for (const zmq::message_t& part : parts) frames.push_back(part.to_string());
  const Verdict verdict = Judge(frames);
  const std::string request_id = frames.size() > 1 ? frames[1] : std::string();
  const std::string reply[] = {"1.0", request_id, verdict.status, verdict.text, verdict.user, ""};
  for (size_t i = 0; i < 6; ++i) {
    const auto flags = i + 1 < 6 ? zmq::send_flags::sndmore : zmq::send_flags::none;
    RetryOnSignal([&] { return socket_.send(zmq::buffer(reply[i]), flags); });
  }
}

ZapHandler::Verdict ZapHandler::Judge(const std::vector<std::string>& frames) {
  const std::string address = frames.size() > 3 ? frames[3] : std::string("?");
  if (frames.size() < 6 || frames[0] != "1.0") return {"500", "malformed ZAP request", ""};
  if (frames[5] != "CURVE" || frames.size() < 7 || frames[6].size() != kCurveKeyBytes) {
    ++refused_;
    LogRefusal("(none, mechanism " + frames[5] + ")", address, "only CURVE clients are admitted");
    return {"400", "not allowed", ""};
  }
  if (allowed_.count(frames[6]) == 0) {
    ++refused_;
    LogRefusal(Z85EncodeKey(frames[6]), address, "key not in the allow-list");
    return {"400", "not allowed", ""};
  }
  ++accepted_;
  return {"200", "OK", Z85EncodeKey(frames[6])};
}

void ZapHandler::LogRefusal(const std::string& key_z85, const std::string& address, std::string_view why) {
  const RateLimiter::Decision d = refusals_.Check(key_z85, SteadySeconds());
  if (!d.admit) return;
  if (d.suppressed_before > 0) {
    log_->warn("refused CURVE key {} from {}: {} ({} earlier refusal(s) of this key not logged)", key_z85, address,
               why, d.suppressed_before);
  } else {
    log_->warn("refused CURVE key {} from {}: {}", key_z85, address, why);
  }
}

}  // namespace ercs
