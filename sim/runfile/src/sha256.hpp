// SHA-256 (FIPS 180-4), used to fingerprint the scene text stored in a run file.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace debrislab::runfile::detail {

/// The 32-byte SHA-256 digest of `message` (FIPS 180-4, section 6.2).
std::array<std::uint8_t, 32> sha256(std::string_view message);

}  // namespace debrislab::runfile::detail
