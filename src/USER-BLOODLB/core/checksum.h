// FNV-1a (64 bit) over bytes: the checksum of the package's restart sections. Not a
// cryptographic hash; it detects the truncations and flipped bytes a restart file can suffer.
#pragma once

#include <cstddef>
#include <cstdint>

namespace bloodlb {

constexpr uint64_t FNV1A64_OFFSET = 0xcbf29ce484222325ULL;
constexpr uint64_t FNV1A64_PRIME = 0x100000001b3ULL;

// h: the hash so far, so a section can be hashed in pieces
inline uint64_t fnv1a64(const void *data, std::size_t bytes, uint64_t h = FNV1A64_OFFSET)
{
  const unsigned char *p = static_cast<const unsigned char *>(data);
  for (std::size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= FNV1A64_PRIME;
  }
  return h;
}

}    // namespace bloodlb
