#include "master/master_access.h"

#include <utility>

#include "proto/curve_keys.h"
#include "proto/endpoint.h"

namespace ercs {

bool BindNeedsCurve(const std::string& endpoint) {
  if (IsLocalOnlyEndpoint(endpoint)) return false;
  const std::string scheme = endpoint.substr(0, endpoint.find("://"));
  for (const char* network : {"tcp", "udp", "pgm", "epgm", "norm", "tipc", "vmci", "ws", "wss"}) {
    if (scheme == network) return true;
  }
  return false;
}

std::string CurveRequiredMessage(const std::string& bind) {
  return "binding " + bind +
         " needs --curve-secret-key and --curve-allow: only loopback binds may run without encryption";
}

StatusOr<MasterAccess> ResolveMasterAccess(const std::string& bind, const std::string& secret_key_file,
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

}  // namespace ercs
