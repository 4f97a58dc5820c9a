// SHA-256 by libsodium (crypto_hash_sha256, FIPS 180-4), the library ZeroMQ's
// CURVE already links. Checked against the standard's test vectors
// (tests/common/sha256_test.cc).
#include "common/sha256.h"

#include <sodium.h>

#include <cstdlib>

namespace ercs {

Sha256Digest Sha256(std::string_view data) {
  // sodium_init is idempotent and thread-safe; it fails only when the
  // library cannot start at all, where nothing of ERCS can run either
  static const bool ready = sodium_init() >= 0;
  if (!ready) std::abort();
  Sha256Digest out;
  crypto_hash_sha256(out.data(), reinterpret_cast<const unsigned char*>(data.data()), data.size());
  return out;
}

std::string Sha256Hex(std::string_view data) {
  const Sha256Digest d = Sha256(data);
  std::string hex(2 * d.size() + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), d.data(), d.size());
  hex.pop_back();  // the terminating NUL sodium_bin2hex writes
  return hex;
}

}  // namespace ercs
