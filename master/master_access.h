// The master's access rules (docs/security.md): which binds need CURVE, and
// what the run flags --bind, --curve-secret-key and --curve-allow resolve
// to. Key files are read with proto/curve_keys.h; local-only endpoints are
// told by proto/endpoint.h (IsLocalOnlyEndpoint, included here). Pure apart
// from reading the key files; safe from any thread.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "proto/endpoint.h"

namespace ercs {

// True if binding `endpoint` without CURVE is refused: any endpoint of a
// transport libzmq can bind (tcp, udp, pgm, epgm, norm, tipc, vmci, ws, wss)
// that is not local-only. (An unknown transport fails to bind anyway, with
// libzmq's own error.)
bool BindNeedsCurve(const std::string& endpoint);

// The message for a bind that needs CURVE and has none.
std::string CurveRequiredMessage(const std::string& bind);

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
[[nodiscard]] StatusOr<MasterAccess> ResolveMasterAccess(const std::string& bind, const std::string& secret_key_file,
                                                         const std::string& allow_path);

}  // namespace ercs
