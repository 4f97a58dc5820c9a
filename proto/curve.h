// CURVE access control for the master's ROUTER: key files, the bind rules,
// and the ZAP handler that admits only allow-listed worker keys.
// docs/security.md and proto/PROTOCOL.md "Access" describe the rules.
//
// Key files hold one Z85 key (40 characters) on a line; lines starting with
// '#' are comments (unless the line is itself a 40-character key: Z85 may
// begin with '#'). `ercs-master keygen` writes PREFIX.key (secret, 0600) and
// PREFIX.pub. An allow-list is such a file with any number of public keys, or
// a directory whose *.pub files are read.
//
// Header-only on purpose (like wire_codec.h): the worker reads key files
// with it without linking ercs_master. Errors never quote a key file's
// contents, so a secret cannot leak into a log.
//
// Threads: everything here is safe from any thread, except that a ZapHandler
// is created and destroyed by one owner thread; it serves ZAP requests on a
// thread of its own that owns only the ZAP socket.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <zmq.h>
#include <zmq.hpp>

#include "common/status.h"
#include "proto/zmq_retry.h"

namespace ercs {

inline constexpr size_t kZ85KeyLength = 40;  // a 32-byte CURVE key in Z85

// True if `text` is a 40-character Z85 encoding of a 32-byte key.
inline bool IsZ85Key(std::string_view text) {
  if (text.size() != kZ85KeyLength) return false;
  uint8_t raw[32];
  const std::string copy(text);
  return zmq_z85_decode(raw, copy.c_str()) != nullptr;
}

// The public key (Z85) of a Z85 secret key. Error if `secret` is not a key or
// this libzmq has no CURVE.
inline StatusOr<std::string> CurvePublicKey(const std::string& secret_z85) {
  if (!IsZ85Key(secret_z85)) return Status::InvalidArgument("not a 40-character Z85 CURVE key");
  char public_z85[kZ85KeyLength + 1] = {};
  if (zmq_curve_public(public_z85, secret_z85.c_str()) != 0) {
    return Status::InvalidArgument(std::string("cannot derive a CURVE public key: ") + zmq_strerror(zmq_errno()));
  }
  return std::string(public_z85);
}

namespace curve_detail {

inline StatusOr<std::string> ReadText(const std::string& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::InvalidArgument("cannot read " + std::string(what) + " '" + path + "': " + std::strerror(errno));
  }
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return Status::InvalidArgument("error reading " + std::string(what) + " '" + path + "'");
  return s.str();
}

// The keys of a key file or allow-list, in order. A bad line is named by
// number only: it may be (part of) a secret.
inline StatusOr<std::vector<std::string>> ParseKeyLines(const std::string& text, const std::string& path,
                                                        std::string_view what) {
  std::vector<std::string> keys;
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const size_t begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos) continue;
    const size_t end = line.find_first_of(" \t\r", begin);
    const std::string token = line.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    const size_t rest = end == std::string::npos ? std::string::npos : line.find_first_not_of(" \t\r", end);
    const bool rest_ok = rest == std::string::npos || line[rest] == '#';
    if (IsZ85Key(token) && rest_ok) {
      keys.push_back(token);
    } else if (line[begin] != '#') {
      return Status::InvalidArgument(std::string(what) + " '" + path + "' line " + std::to_string(number) +
                           " is not a 40-character Z85 key");
    }
  }
  return keys;
}

}  // namespace curve_detail

// Reads a file holding exactly one key. `secret`: the file must not be
// readable or writable by group or others (like ssh, a leaked secret is
// refused rather than used). Returns the key in Z85.
inline StatusOr<std::string> ReadKeyFile(const std::string& path, bool secret) {
  const std::string what = secret ? "CURVE secret key file" : "CURVE public key file";
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    return Status::InvalidArgument("cannot read " + what + " '" + path + "': " + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) return Status::InvalidArgument(what + " '" + path + "' is not a regular file");
  if (secret && (st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return Status::InvalidArgument(what + " '" + path + "' is accessible by group or others (mode " + mode +
                         "); run chmod 600 on it");
  }
  StatusOr<std::string> text = curve_detail::ReadText(path, what);
  if (!text.ok()) return text.status();
  StatusOr<std::vector<std::string>> keys = curve_detail::ParseKeyLines(*text, path, what);
  if (!keys.ok()) return keys.status();
  if (keys->size() != 1) {
    return Status::InvalidArgument(what + " '" + path + "' holds " + std::to_string(keys->size()) +
                         " keys; expected exactly one");
  }
  return keys->front();
}

// A CURVE key pair in Z85 (40 characters each).
struct CurveKeyPair {
  std::string public_key;
  std::string secret_key;
};

// A fresh key pair from zmq_curve_keypair. Error if libzmq has no CURVE.
[[nodiscard]] inline StatusOr<CurveKeyPair> GenerateCurveKeyPair();

// `ercs-master keygen --out PREFIX`: writes PREFIX.key (the secret, mode
// 0600) and PREFIX.pub (the public key, 0644). Refuses if either exists;
// on error nothing is left behind. Returns the public key.
[[nodiscard]] inline StatusOr<std::string> WriteKeyPairFiles(const std::string& prefix);

// Reads an allow-list: a file of public keys (at least one), or a directory
// whose *.pub files hold them (at least one key in all).
[[nodiscard]] inline StatusOr<std::vector<std::string>> ReadAllowList(const std::string& path);

// True for endpoints reachable only from this machine: tcp:// on 127.0.0.0/8,
// ::1 or localhost, and ipc:// and inproc://. Anything else (including
// tcp://*, interface names and other transports) is not.
inline bool IsLocalOnlyEndpoint(const std::string& endpoint);

// True if binding `endpoint` without CURVE is refused: any endpoint of a
// transport libzmq can bind (tcp, udp, pgm, epgm, norm, tipc, vmci, ws, wss)
// that is not local-only. (An unknown transport fails to bind anyway, with
// libzmq's own error.)
inline bool BindNeedsCurve(const std::string& endpoint);

// The message for a bind that needs CURVE and has none.
inline std::string CurveRequiredMessage(const std::string& bind);

// What the master's access rules decide for its flags.
struct MasterAccess {
  bool curve = false;
  std::string secret_key;                 // Z85; empty without CURVE
  std::string public_key;                 // Z85, derived from secret_key
  std::vector<std::string> allowed_keys;  // Z85 worker public keys
};

// The rules of docs/security.md: a bind that BindNeedsCurve needs both
// `secret_key_file` and `allow_path`; either one needs the other; bad key
// files are errors naming the file. Loopback binds may use CURVE too.
[[nodiscard]] inline StatusOr<MasterAccess> ResolveMasterAccess(const std::string& bind,
                                                                const std::string& secret_key_file,
                                                                const std::string& allow_path);

// Serves ZAP (RFC 27) on inproc://zeromq.zap.01 of `context`: a CURVE client
// whose public key is allowed gets 200 (its Z85 key becomes the connection's
// User-Id), anything else 400. A refusal is logged to "ercs.broker" as one
// line naming the client's public key and address; repeats of one key are
// summarised at most once a minute, and at most 20 refusal lines are written
// per 10 s in all, so a reconnecting or hostile client cannot flood the log.
//
// Start it before binding the CURVE socket and destroy it after closing that
// socket: while it runs no unlisted key gets in. Without a handler libzmq
// would admit every key.
class ZapHandler {
 public:
  // Error if the ZAP endpoint is taken (another handler in this context).
  [[nodiscard]] static StatusOr<std::unique_ptr<ZapHandler>> Start(zmq::context_t& context,
                                                                   const std::vector<std::string>& allowed_z85);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

  int64_t accepted() const { return accepted_.load(); }
  int64_t refused() const { return refused_.load(); }

 private:
  ZapHandler(zmq::socket_t socket, std::set<std::string> allowed);
  void Loop();

  zmq::socket_t socket_;
  const std::set<std::string> allowed_;  // 32-byte binary keys
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> accepted_{0};
  std::atomic<int64_t> refused_{0};
  std::thread thread_;
};

// A private 0700 folder holding the key files of this run's local workers:
// the master's public key and an ephemeral worker key pair (made in memory,
// never shown). Removed with its files on destruction.
class LocalWorkerKeys {
 public:
  // `server_public_key`: the master's. Error if the folder cannot be made.
  [[nodiscard]] static StatusOr<std::unique_ptr<LocalWorkerKeys>> Create(const std::string& server_public_key);
  ~LocalWorkerKeys();
  LocalWorkerKeys(const LocalWorkerKeys&) = delete;
  LocalWorkerKeys& operator=(const LocalWorkerKeys&) = delete;

  const std::string& public_key() const { return public_key_; }  // to allow
  // --curve-server-key FILE --curve-secret-key FILE for ercs-worker serve.
  std::vector<std::string> WorkerArgs() const;

 private:
  LocalWorkerKeys() = default;
  std::string dir_;
  std::string public_key_;
};

// --- implementation -------------------------------------------------------------

namespace curve_detail {

inline std::shared_ptr<spdlog::logger> Log() {
  static const std::shared_ptr<spdlog::logger> log = [] {
    if (auto existing = spdlog::get("ercs.broker")) return existing;
    return spdlog::stderr_color_mt("ercs.broker");
  }();
  return log;
}

inline std::string Errno() { return std::strerror(errno); }

// Writes `text` to a new file (never an existing one, never through a
// symlink) with `mode`, whatever the umask; flushed to disk.
inline Status WriteNewFile(const std::string& path, const std::string& text, mode_t mode) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
  if (fd < 0) {
    if (errno == EEXIST) return Status::InvalidArgument("refusing to overwrite '" + path + "'");
    return Status::InvalidArgument("cannot create '" + path + "': " + Errno());
  }
  bool ok = fchmod(fd, mode) == 0;
  size_t done = 0;
  while (ok && done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<size_t>(n);
  }
  ok = ok && fsync(fd) == 0;
  const std::string error = Errno();
  ok = close(fd) == 0 && ok;
  if (!ok) {
    unlink(path.c_str());
    return Status::InvalidArgument("cannot write '" + path + "': " + error);
  }
  return OkStatus();
}

// Overwrites a string holding a secret before it is freed.
inline void Wipe(std::string& s) {
  volatile char* p = s.data();
  for (size_t i = 0; i < s.size(); ++i) p[i] = 0;
  s.clear();
}

inline std::string Z85Encode(const std::string& raw) {
  char out[kZ85KeyLength + 1] = {};
  if (raw.size() != 32 || !zmq_z85_encode(out, reinterpret_cast<const uint8_t*>(raw.data()), 32)) {
    return "(not a 32-byte key)";
  }
  return out;
}

inline std::string Z85Decode(const std::string& z85) {
  uint8_t raw[32];
  if (!zmq_z85_decode(raw, z85.c_str())) return {};
  return std::string(reinterpret_cast<const char*>(raw), 32);
}

// Refusal lines: at most one per key per minute (with a count of the
// repeats) and at most 20 per 10 s in all. Used by the ZAP thread only.
class RefusalLog {
 public:
  void Report(const std::string& key_z85, const std::string& address, std::string_view why) {
    using namespace std::chrono;
    const double now = duration<double>(steady_clock::now().time_since_epoch()).count();
    if (entries_.size() > 1000) Prune(now);
    Entry& e = entries_[key_z85];
    if (e.logged_at > 0 && now - e.logged_at < kPerKeyS) {
      ++e.suppressed;
      return;
    }
    if (now - window_start_ >= kWindowS) {
      window_start_ = now;
      in_window_ = 0;
    }
    if (in_window_ >= kPerWindow) {
      ++e.suppressed;
      return;
    }
    ++in_window_;
    e.logged_at = now;
    if (e.suppressed > 0) {
      Log()->warn("refused CURVE key {} from {}: {} ({} earlier refusal(s) of this key not logged)", key_z85,
                  address, why, e.suppressed);
      e.suppressed = 0;
    } else {
      Log()->warn("refused CURVE key {} from {}: {}", key_z85, address, why);
    }
  }

 private:
  static constexpr double kPerKeyS = 60;
  static constexpr double kWindowS = 10;
  static constexpr int kPerWindow = 20;
  struct Entry {
    double logged_at = 0;
    int64_t suppressed = 0;
  };
  void Prune(double now) {
    for (auto it = entries_.begin(); it != entries_.end();) {
      it = now - it->second.logged_at > kPerKeyS ? entries_.erase(it) : std::next(it);
    }
    if (entries_.size() > 1000) entries_.clear();  // a flood of fresh keys
  }
  std::map<std::string, Entry> entries_;
  double window_start_ = -1e300;
  int in_window_ = 0;
};

}  // namespace curve_detail

inline StatusOr<CurveKeyPair> GenerateCurveKeyPair() {
  char public_key[kZ85KeyLength + 1] = {};
  char secret_key[kZ85KeyLength + 1] = {};
  if (zmq_curve_keypair(public_key, secret_key) != 0) {
    return Status::InvalidArgument(std::string("cannot make a CURVE key pair (is libzmq built with CURVE?): ") +
                         zmq_strerror(zmq_errno()));
  }
  CurveKeyPair pair{public_key, secret_key};
  volatile char* p = secret_key;
  for (size_t i = 0; i < sizeof(secret_key); ++i) p[i] = 0;
  return pair;
}

inline StatusOr<std::string> WriteKeyPairFiles(const std::string& prefix) {
  if (prefix.empty()) return Status::InvalidArgument("--out needs a path prefix");
  const std::string key_path = prefix + ".key";
  const std::string pub_path = prefix + ".pub";
  for (const std::string& path : {key_path, pub_path}) {
    struct stat st {};
    if (lstat(path.c_str(), &st) == 0) return Status::InvalidArgument("refusing to overwrite '" + path + "'");
  }
  StatusOr<CurveKeyPair> pair = GenerateCurveKeyPair();
  if (!pair.ok()) return pair.status();
  std::string secret_text = "# ERCS CURVE secret key: keep private (mode 0600), never share\n" +
                            pair->secret_key + "\n";
  Status s = curve_detail::WriteNewFile(key_path, secret_text, 0600);
  curve_detail::Wipe(secret_text);
  curve_detail::Wipe(pair.value().secret_key);
  if (!s.ok()) return s;
  const std::string name = std::filesystem::path(prefix).filename().string();
  s = curve_detail::WriteNewFile(pub_path, "# ERCS CURVE public key " + name + "\n" + pair->public_key + "\n", 0644);
  if (!s.ok()) {
    unlink(key_path.c_str());
    return s;
  }
  return pair->public_key;
}

inline StatusOr<std::vector<std::string>> ReadAllowList(const std::string& path) {
  std::error_code ec;
  const bool is_dir = std::filesystem::is_directory(path, ec);
  if (!is_dir) {
    StatusOr<std::string> text = curve_detail::ReadText(path, "CURVE allow-list");
    if (!text.ok()) return text.status();
    StatusOr<std::vector<std::string>> keys = curve_detail::ParseKeyLines(*text, path, "CURVE allow-list");
    if (!keys.ok()) return keys.status();
    if (keys->empty()) return Status::InvalidArgument("CURVE allow-list '" + path + "' lists no keys");
    return keys;
  }
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
    if (entry.path().extension() == ".pub" && entry.is_regular_file(ec)) files.push_back(entry.path().string());
  }
  if (ec) return Status::InvalidArgument("cannot list CURVE allow-list folder '" + path + "': " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<std::string> keys;
  for (const std::string& file : files) {
    StatusOr<std::string> text = curve_detail::ReadText(file, "CURVE public key file");
    if (!text.ok()) return text.status();
    StatusOr<std::vector<std::string>> more = curve_detail::ParseKeyLines(*text, file, "CURVE public key file");
    if (!more.ok()) return more.status();
    keys.insert(keys.end(), more->begin(), more->end());
  }
  if (keys.empty()) return Status::InvalidArgument("CURVE allow-list folder '" + path + "' has no *.pub file with a key");
  return keys;
}

inline bool IsLocalOnlyEndpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  if (endpoint.rfind("tcp://", 0) != 0) return false;
  const std::string rest = endpoint.substr(6);
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos || rest.find(';') != std::string::npos) return false;
  std::string host = rest.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  if (host == "localhost") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) {
    if (IN6_IS_ADDR_LOOPBACK(&v6)) return true;
    return IN6_IS_ADDR_V4MAPPED(&v6) && v6.s6_addr[12] == 127;
  }
  return false;
}

inline bool BindNeedsCurve(const std::string& endpoint) {
  if (IsLocalOnlyEndpoint(endpoint)) return false;
  const std::string scheme = endpoint.substr(0, endpoint.find("://"));
  for (const char* network : {"tcp", "udp", "pgm", "epgm", "norm", "tipc", "vmci", "ws", "wss"}) {
    if (scheme == network) return true;
  }
  return false;
}

inline std::string CurveRequiredMessage(const std::string& bind) {
  return "binding " + bind +
         " needs --curve-secret-key and --curve-allow: only loopback binds may run without encryption";
}

inline StatusOr<MasterAccess> ResolveMasterAccess(const std::string& bind, const std::string& secret_key_file,
                                                  const std::string& allow_path) {
  MasterAccess access;
  if (secret_key_file.empty() && allow_path.empty()) {
    if (BindNeedsCurve(bind)) return Status::InvalidArgument(CurveRequiredMessage(bind));
    return access;
  }
  if (allow_path.empty()) {
    return Status::InvalidArgument("--curve-secret-key needs --curve-allow (the worker public keys to admit)");
  }
  if (secret_key_file.empty()) {
    return Status::InvalidArgument("--curve-allow needs --curve-secret-key (the master's secret key)");
  }
  StatusOr<std::string> secret = ReadKeyFile(secret_key_file, true);
  if (!secret.ok()) return secret.status();
  StatusOr<std::string> public_key = CurvePublicKey(*secret);
  if (!public_key.ok()) return public_key.status();
  StatusOr<std::vector<std::string>> allowed = ReadAllowList(allow_path);
  if (!allowed.ok()) return allowed.status();
  access.curve = true;
  access.secret_key = std::move(secret).value();
  access.public_key = std::move(public_key).value();
  access.allowed_keys = std::move(allowed).value();
  return access;
}

// --- ZAP ----------------------------------------------------------------------

inline StatusOr<std::unique_ptr<ZapHandler>> ZapHandler::Start(zmq::context_t& context,
                                                               const std::vector<std::string>& allowed_z85) {
  std::set<std::string> allowed;
  for (const std::string& key : allowed_z85) {
    std::string raw = IsZ85Key(key) ? curve_detail::Z85Decode(key) : std::string();
    if (raw.empty()) return Status::InvalidArgument("allowed CURVE key is not a 40-character Z85 key");
    allowed.insert(std::move(raw));
  }
  (void)curve_detail::Log();  // made here, on the owner's thread, before the ZAP thread logs
  zmq::socket_t socket;
  try {
    socket = zmq::socket_t(context, zmq::socket_type::rep);
    socket.set(zmq::sockopt::linger, 0);
    socket.bind("inproc://zeromq.zap.01");
  } catch (const zmq::error_t& e) {
    return Status::InvalidArgument(std::string("cannot start the CURVE authenticator (ZAP): ") + e.what());
  }
  return std::unique_ptr<ZapHandler>(new ZapHandler(std::move(socket), std::move(allowed)));
}

inline ZapHandler::ZapHandler(zmq::socket_t socket, std::set<std::string> allowed)
    : socket_(std::move(socket)), allowed_(std::move(allowed)) {
  thread_ = std::thread([this] { Loop(); });
}

inline ZapHandler::~ZapHandler() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

inline void ZapHandler::Loop() {
  curve_detail::RefusalLog refusals;
  for (;;) {
    if (stop_.load()) break;
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, std::chrono::milliseconds(50));
      if (!(item.revents & ZMQ_POLLIN)) continue;
      // a whole request: version, request id, domain, address, identity,
      // mechanism, credentials...
      std::vector<std::string> frames;
      bool more = true;
      while (more) {
        zmq::message_t part;
        if (!RetryOnSignal([&] { return socket_.recv(part, zmq::recv_flags::none); })) break;
        more = part.more();
        if (frames.size() < 16) frames.push_back(part.to_string());
      }
      std::string status = "400", text = "not allowed", user;
      const std::string request_id = frames.size() > 1 ? frames[1] : std::string();
      const std::string address = frames.size() > 3 ? frames[3] : std::string("?");
      if (frames.size() < 6 || frames[0] != "1.0") {
        status = "500";
        text = "malformed ZAP request";
      } else if (frames[5] != "CURVE" || frames.size() < 7 || frames[6].size() != 32) {
        ++refused_;
        refusals.Report("(none, mechanism " + frames[5] + ")", address, "only CURVE clients are admitted");
      } else if (allowed_.count(frames[6]) == 0) {
        ++refused_;
        refusals.Report(curve_detail::Z85Encode(frames[6]), address, "key not in the allow-list");
      } else {
        ++accepted_;
        status = "200";
        text = "OK";
        user = curve_detail::Z85Encode(frames[6]);
      }
      const std::string reply[] = {"1.0", request_id, status, text, user, ""};
      for (size_t i = 0; i < 6; ++i) {
        const auto flags = i + 1 < 6 ? zmq::send_flags::sndmore : zmq::send_flags::none;
        RetryOnSignal([&] { return socket_.send(zmq::buffer(reply[i]), flags); });
      }
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;  // only the poll: the rest retries
      if (e.num() == ETERM) break;
      curve_detail::Log()->error("CURVE authenticator: {}", e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  socket_.close();
}

// --- keys of local workers ------------------------------------------------------

inline StatusOr<std::unique_ptr<LocalWorkerKeys>> LocalWorkerKeys::Create(const std::string& server_public_key) {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/ercs-curve.XXXXXX";
  if (!mkdtemp(pattern.data())) {
    return Status::InvalidArgument("cannot create a private folder for local worker keys: " + curve_detail::Errno());
  }
  std::unique_ptr<LocalWorkerKeys> keys(new LocalWorkerKeys());
  keys->dir_ = pattern;  // mkdtemp makes it 0700
  StatusOr<CurveKeyPair> pair = GenerateCurveKeyPair();
  if (!pair.ok()) return pair.status();
  keys->public_key_ = pair->public_key;
  Status s = curve_detail::WriteNewFile(keys->dir_ + "/master.pub", server_public_key + "\n", 0600);
  if (!s.ok()) return s;
  std::string secret_text = pair->secret_key + "\n";
  s = curve_detail::WriteNewFile(keys->dir_ + "/worker.key", secret_text, 0600);
  curve_detail::Wipe(secret_text);
  curve_detail::Wipe(pair.value().secret_key);
  if (!s.ok()) return s;
  return keys;
}

inline LocalWorkerKeys::~LocalWorkerKeys() {
  if (dir_.empty()) return;
  unlink((dir_ + "/worker.key").c_str());
  unlink((dir_ + "/master.pub").c_str());
  rmdir(dir_.c_str());
}

inline std::vector<std::string> LocalWorkerKeys::WorkerArgs() const {
  return {"--curve-server-key", dir_ + "/master.pub", "--curve-secret-key", dir_ + "/worker.key"};
}

}  // namespace ercs
