// FNV-1a 64 against the published test vectors of its authors (Fowler/Noll/Vo), and the
// properties the restart sections rely on: hashing in pieces equals hashing at once, and one
// flipped bit or one missing byte changes the hash.
#include "checksum.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

using bloodlb::fnv1a64;

TEST(Checksum, PublishedVectors)
{
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ULL);
}

TEST(Checksum, PiecesEqualWhole)
{
  std::vector<double> v(1000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.1 * i - 3.0;
  const uint64_t whole = fnv1a64(v.data(), v.size() * sizeof(double));
  const uint64_t head = fnv1a64(v.data(), 37 * sizeof(double));
  EXPECT_EQ(fnv1a64(v.data() + 37, (v.size() - 37) * sizeof(double), head), whole);
}

TEST(Checksum, EveryBitFlipAndTruncationIsSeen)
{
  std::vector<unsigned char> b(64);
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = (unsigned char) (i * 37 + 11);
  const uint64_t h0 = fnv1a64(b.data(), b.size());
  for (std::size_t i = 0; i < b.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      b[i] ^= (unsigned char) (1u << bit);
      EXPECT_NE(fnv1a64(b.data(), b.size()), h0) << "byte " << i << " bit " << bit;
      b[i] ^= (unsigned char) (1u << bit);
    }
  EXPECT_NE(fnv1a64(b.data(), b.size() - 1), h0);
}
