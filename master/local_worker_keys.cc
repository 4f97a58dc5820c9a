#include "master/local_worker_keys.h"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "proto/curve_keys.h"

namespace ercs {

StatusOr<std::unique_ptr<LocalWorkerKeys>> LocalWorkerKeys::Create(const std::string& server_public_key) {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/ercs-curve.XXXXXX";
  if (!mkdtemp(pattern.data())) {
    return Status::InvalidArgument(std::string("cannot create a private folder for local worker keys: ") +
                                   std::strerror(errno));
  }
  std::unique_ptr<LocalWorkerKeys> keys(new LocalWorkerKeys());
  keys->dir_ = pattern;  // mkdtemp makes it 0700
  StatusOr<CurveKeyPair> pair = GenerateCurveKeyPair();
  if (!pair.ok()) return pair.status();
  keys->public_key_ = pair->public_key;
  Status s = WriteNewKeyFile(keys->dir_ + "/master.pub", server_public_key + "\n", 0600);
  if (!s.ok()) return s;
  std::string secret_text = pair->secret_key + "\n";
  s = WriteNewKeyFile(keys->dir_ + "/worker.key", secret_text, 0600);
  WipeSecret(secret_text);
  WipeSecret(pair.value().secret_key);
  if (!s.ok()) return s;
  return keys;
}

LocalWorkerKeys::~LocalWorkerKeys() {
  if (dir_.empty()) return;
  unlink((dir_ + "/worker.key").c_str());
  unlink((dir_ + "/master.pub").c_str());
  rmdir(dir_.c_str());
}

std::vector<std::string> LocalWorkerKeys::WorkerArgs() const {
  return {"--curve-server-key", dir_ + "/master.pub", "--curve-secret-key", dir_ + "/worker.key"};
}

}  // namespace ercs
