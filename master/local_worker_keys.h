// LocalWorkerKeys: the CURVE keys of the workers a CURVE master starts on its
// own machine (--local-workers). A private 0700 folder holds the master's
// public key and an ephemeral worker key pair (made in memory, never shown);
// the master admits that public key for this run only. The folder and its
// files are removed on destruction. Not thread-safe (one owner).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace ercs {

class LocalWorkerKeys {
 public:
  // `server_public_key`: the master's (Z85). Error if the folder or its
  // files cannot be made.
  [[nodiscard]] static StatusOr<std::unique_ptr<LocalWorkerKeys>> Create(const std::string& server_public_key);
  ~LocalWorkerKeys();
  LocalWorkerKeys(const LocalWorkerKeys&) = delete;
  LocalWorkerKeys& operator=(const LocalWorkerKeys&) = delete;

  // The workers' public key (Z85), to allow.
  const std::string& public_key() const { return public_key_; }
  // --curve-server-key FILE --curve-secret-key FILE for ercs-worker serve.
  std::vector<std::string> WorkerArgs() const;

 private:
  LocalWorkerKeys() = default;
  std::string dir_;
  std::string public_key_;
};

}  // namespace ercs
