// SHA-256 (FIPS 180-4), for content addressing of scenes, demonstrations and programs.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace virep {

/// Incremental SHA-256: Update() with the bytes in pieces, HexDigest() of all so far.
class Sha256 {
 public:
  Sha256();
  void Update(std::string_view data);
  std::string HexDigest() const;

 private:
  std::array<std::uint32_t, 8> h_;
  std::array<unsigned char, 64> block_{};
  size_t buffered_{0};
  std::uint64_t total_{0};
};

/// Lower-case hex SHA-256 digest of `data`.
std::string Sha256Hex(std::string_view data);

}  // namespace virep
