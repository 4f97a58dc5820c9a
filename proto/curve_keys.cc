#include "proto/curve_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <zmq.h>

#include "common/os/unique_fd.h"

namespace ercs {
namespace {

std::string Errno() { return std::strerror(errno); }

StatusOr<std::string> ReadText(const std::string& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::InvalidArgument("cannot read " + std::string(what) + " '" + path + "': " + Errno());
  }
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return Status::InvalidArgument("error reading " + std::string(what) + " '" + path + "'");
  return s.str();
}

// The keys of a key file or allow-list, in order. A bad line is named by
// number only: it may be (part of) a secret.
StatusOr<std::vector<std::string>> ParseKeyLines(const std::string& text, const std::string& path,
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

// The keys of every *.pub file in `dir`, in file-name order.
StatusOr<std::vector<std::string>> ReadAllowFolder(const std::string& dir) {
  std::error_code ec;
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".pub" && entry.is_regular_file(ec)) files.push_back(entry.path().string());
  }
  if (ec) return Status::InvalidArgument("cannot list CURVE allow-list folder '" + dir + "': " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<std::string> keys;
  for (const std::string& file : files) {
    StatusOr<std::string> text = ReadText(file, "CURVE public key file");
    if (!text.ok()) return text.status();
    StatusOr<std::vector<std::string>> more = ParseKeyLines(*text, file, "CURVE public key file");
    if (!more.ok()) return more.status();
    keys.insert(keys.end(), more->begin(), more->end());
  }
  if (keys.empty()) {
    return Status::InvalidArgument("CURVE allow-list folder '" + dir + "' has no *.pub file with a key");
  }
  return keys;
}

}  // namespace

bool IsZ85Key(std::string_view text) {
  if (text.size() != kZ85KeyLength) return false;
  uint8_t raw[kCurveKeyBytes];
  const std::string copy(text);
  return zmq_z85_decode(raw, copy.c_str()) != nullptr;
}

std::string Z85EncodeKey(std::string_view raw) {
  char out[kZ85KeyLength + 1] = {};
  if (raw.size() != kCurveKeyBytes ||
      !zmq_z85_encode(out, reinterpret_cast<const uint8_t*>(raw.data()), kCurveKeyBytes)) {
    return "(not a 32-byte key)";
  }
  return out;
}

std::string Z85DecodeKey(std::string_view z85) {
  if (!IsZ85Key(z85)) return {};
  uint8_t raw[kCurveKeyBytes];
  const std::string copy(z85);
  if (!zmq_z85_decode(raw, copy.c_str())) return {};
  return std::string(reinterpret_cast<const char*>(raw), kCurveKeyBytes);
}

StatusOr<std::string> CurvePublicKey(const std::string& secret_z85) {
  if (!IsZ85Key(secret_z85)) return Status::InvalidArgument("not a 40-character Z85 CURVE key");
  char public_z85[kZ85KeyLength + 1] = {};
  if (zmq_curve_public(public_z85, secret_z85.c_str()) != 0) {
    return Status::InvalidArgument(std::string("cannot derive a CURVE public key: ") + zmq_strerror(zmq_errno()));
  }
  return std::string(public_z85);
}

StatusOr<CurveKeyPair> GenerateCurveKeyPair() {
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

StatusOr<std::string> ReadKeyFile(const std::string& path, bool secret) {
  const std::string what = secret ? "CURVE secret key file" : "CURVE public key file";
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    return Status::InvalidArgument("cannot read " + what + " '" + path + "': " + Errno());
  }
  if (!S_ISREG(st.st_mode)) return Status::InvalidArgument(what + " '" + path + "' is not a regular file");
  if (secret && (st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return Status::InvalidArgument(what + " '" + path + "' is accessible by group or others (mode " + mode +
                                   "); run chmod 600 on it");
  }
  StatusOr<std::string> text = ReadText(path, what);
  if (!text.ok()) return text.status();
  StatusOr<std::vector<std::string>> keys = ParseKeyLines(*text, path, what);
  if (!keys.ok()) return keys.status();
  if (keys->size() != 1) {
    return Status::InvalidArgument(what + " '" + path + "' holds " + std::to_string(keys->size()) +
                                   " keys; expected exactly one");
  }
  return keys->front();
}

StatusOr<std::vector<std::string>> ReadAllowList(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return ReadAllowFolder(path);
  StatusOr<std::string> text = ReadText(path, "CURVE allow-list");
  if (!text.ok()) return text.status();
  StatusOr<std::vector<std::string>> keys = ParseKeyLines(*text, path, "CURVE allow-list");
  if (!keys.ok()) return keys.status();
  if (keys->empty()) return Status::InvalidArgument("CURVE allow-list '" + path + "' lists no keys");
  return keys;
}

Status WriteNewKeyFile(const std::string& path, const std::string& text, mode_t mode) {
  UniqueFd fd(open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode));
  if (!fd.valid()) {
    if (errno == EEXIST) return Status::InvalidArgument("refusing to overwrite '" + path + "'");
    return Status::InvalidArgument("cannot create '" + path + "': " + Errno());
  }
  bool ok = fchmod(fd.get(), mode) == 0;
  size_t done = 0;
  while (ok && done < text.size()) {
    const ssize_t n = write(fd.get(), text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<size_t>(n);
  }
  ok = ok && fsync(fd.get()) == 0;
  const std::string error = Errno();
  // close's own failure counts too (a deferred write error)
  ok = close(fd.Release()) == 0 && ok;
  if (!ok) {
    unlink(path.c_str());
    return Status::InvalidArgument("cannot write '" + path + "': " + error);
  }
  return OkStatus();
}

void WipeSecret(std::string& secret) {
  volatile char* p = secret.data();
  for (size_t i = 0; i < secret.size(); ++i) p[i] = 0;
  secret.clear();
}

StatusOr<std::string> WriteKeyPairFiles(const std::string& prefix) {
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
  Status s = WriteNewKeyFile(key_path, secret_text, 0600);
  WipeSecret(secret_text);
  WipeSecret(pair.value().secret_key);
  if (!s.ok()) return s;
  const std::string name = std::filesystem::path(prefix).filename().string();
  s = WriteNewKeyFile(pub_path, "# ERCS CURVE public key " + name + "\n" + pair->public_key + "\n", 0644);
  if (!s.ok()) {
    unlink(key_path.c_str());
    return s;
  }
  return pair->public_key;
}

}  // namespace ercs
