// SHA-256 (FIPS 180-4), for content keys such as the job key
// (master/job_key.h): a collision-resistant digest of a byte string. Pure,
// no I/O, thread-compatible (no shared state). Not for secrets: nothing
// here is constant-time.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace ercs {

using Sha256Digest = std::array<uint8_t, 32>;

Sha256Digest Sha256(std::string_view data);

// The digest as 64 lower-case hex digits.
std::string Sha256Hex(std::string_view data);

}  // namespace ercs
