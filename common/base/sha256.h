// SHA-256 (FIPS 180-4), for content addressing of scenes, demonstrations and programs.
#pragma once

#include <string>
#include <string_view>

namespace virep {

/// Lower-case hex SHA-256 digest of `data`.
std::string Sha256Hex(std::string_view data);

}  // namespace virep
