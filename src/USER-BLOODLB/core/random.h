// Counter-based random numbers: pure functions of their keys, so a stream does not depend on
// the processor grid, the order of atoms or a restart.
#pragma once

#include <cstdint>

namespace bloodlb {

// splitmix64 finaliser (Steele, Lea & Flood 2014): a bijective 64-bit mix
inline uint64_t splitmix64(uint64_t x)
{
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// the top 53 bits as a double in [0, 1)
inline double unit_interval(uint64_t h) { return (h >> 11) * (1.0 / 9007199254740992.0); }

}    // namespace bloodlb
