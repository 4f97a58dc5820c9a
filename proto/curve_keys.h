// CURVE key files: Z85 keys, key pairs, and the files that hold them. Both
// sides read keys with these (the worker its own secret and the master's
// public key; the master its secret and the allow-list); the master's bind
// rules and its ZAP handler are in master/ (master_access.h, zap_handler.h).
// docs/security.md and proto/PROTOCOL.md "Access" describe the rules.
//
// Key files hold one Z85 key (40 characters) on a line; lines starting with
// '#' are comments (unless the line is itself a 40-character key: Z85 may
// begin with '#'). `ercs-master keygen` writes PREFIX.key (secret, 0600) and
// PREFIX.pub. An allow-list is such a file with any number of public keys, or
// a directory whose *.pub files are read. Errors never quote a key file's
// contents, so a secret cannot leak into a log.
//
// Pure functions of their arguments and the file system: safe from any
// thread.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace ercs {

inline constexpr size_t kZ85KeyLength = 40;  // a 32-byte CURVE key in Z85
inline constexpr size_t kCurveKeyBytes = 32;

// True if `text` is a 40-character Z85 encoding of a 32-byte key.
bool IsZ85Key(std::string_view text);

// A 32-byte binary key in Z85, or "(not a 32-byte key)" if `raw` is not one.
std::string Z85EncodeKey(std::string_view raw);
// The 32 bytes of a Z85 key; empty if `z85` is not a Z85 key.
std::string Z85DecodeKey(std::string_view z85);

// The public key (Z85) of a Z85 secret key. Error if `secret` is not a key or
// this libzmq has no CURVE.
[[nodiscard]] StatusOr<std::string> CurvePublicKey(const std::string& secret_z85);

// A CURVE key pair in Z85 (40 characters each).
struct CurveKeyPair {
  std::string public_key;
  std::string secret_key;
};

// A fresh key pair from zmq_curve_keypair. Error if libzmq has no CURVE.
[[nodiscard]] StatusOr<CurveKeyPair> GenerateCurveKeyPair();

// Reads a file holding exactly one key. `secret`: the file must not be
// readable or writable by group or others (like ssh, a leaked secret is
// refused rather than used). Returns the key in Z85.
[[nodiscard]] StatusOr<std::string> ReadKeyFile(const std::string& path, bool secret);

// Reads an allow-list: a file of public keys (at least one), or a directory
// whose *.pub files hold them (at least one key in all).
[[nodiscard]] StatusOr<std::vector<std::string>> ReadAllowList(const std::string& path);

// `ercs-master keygen --out PREFIX`: writes PREFIX.key (the secret, mode
// 0600) and PREFIX.pub (the public key, 0644). Refuses if either exists;
// on error nothing is left behind. Returns the public key.
[[nodiscard]] StatusOr<std::string> WriteKeyPairFiles(const std::string& prefix);

// Writes `text` to a new file (never an existing one, never through a
// symlink) with `mode`, whatever the umask; flushed to disk. On error no
// file is left behind.
[[nodiscard]] Status WriteNewKeyFile(const std::string& path, const std::string& text, mode_t mode);

// Overwrites a string holding a secret before it is freed.
void WipeSecret(std::string& secret);

}  // namespace ercs
