#include "force_chunks.h"

#include <algorithm>
#include <stdexcept>

namespace bloodlb {

void ChunkedForce::reset(int nx, int ny, int nz)
{
  n_[0] = nx;
  n_[1] = ny;
  n_[2] = nz;
  W_ = Lattice::chunk_width();
  const int nchunks = (nx + W_ - 1) / W_;
  words_ = (nchunks + 63) / 64;
  mask_.assign((std::size_t) ny * nz * words_, 0);
  start_.assign((std::size_t) ny * nz + 1, 0);
  value_.clear();
  dirty_.clear();
  chunks_ = 0;
  committed_ = false;
}

void ChunkedForce::clear()
{
  for (std::size_t r : dirty_) std::fill(mask_.begin() + r * words_, mask_.begin() + (r + 1) * words_, 0);
  dirty_.clear();
  chunks_ = 0;
  committed_ = false;
}

void ChunkedForce::mark(int i0, int i1, int j, int k)
{
  if (committed_) throw std::logic_error("ChunkedForce::mark after commit");
  i0 = std::max(i0, 0);
  i1 = std::min(i1, n_[0]);
  if (i0 >= i1 || j < 0 || j >= n_[1] || k < 0 || k >= n_[2]) return;
  const std::size_t r = (std::size_t) k * n_[1] + j;
  std::uint64_t *m = mask_.data() + r * words_;
  bool was_clean = true;
  for (int w = 0; w < words_; ++w) was_clean = was_clean && m[w] == 0;
  if (was_clean) dirty_.push_back(r);
  for (int c = i0 / W_; c <= (i1 - 1) / W_; ++c) m[c >> 6] |= std::uint64_t{1} << (c & 63);
}

void ChunkedForce::commit()
{
  // the marked rows are few; the row starts are a prefix sum over every row (ny*nz, not the
  // lattice's nx*ny*nz), so only the rows after a marked one need it
  std::sort(dirty_.begin(), dirty_.end());
  const std::size_t rows = (std::size_t) n_[1] * n_[2];
  std::size_t total = 0, next = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    start_[r] = total;
    if (next < dirty_.size() && dirty_[next] == r) {
      for (int w = 0; w < words_; ++w) total += (std::size_t) __builtin_popcountll(mask_[r * words_ + w]);
      ++next;
    }
  }
  start_[rows] = total;
  chunks_ = total;
  value_.assign(3 * (std::size_t) W_ * total, 0.0);
  committed_ = true;
}

const double *ChunkedForce::slot(int i, int j, int k) const
{
  if (!committed_ || i < 0 || i >= n_[0] || j < 0 || j >= n_[1] || k < 0 || k >= n_[2]) return nullptr;
  const std::size_t r = (std::size_t) k * n_[1] + j;
  const std::uint64_t *m = mask_.data() + r * words_;
  const int c = i / W_;
  if (!((m[c >> 6] >> (c & 63)) & 1)) return nullptr;
  std::size_t rank = 0;    // the row's flagged chunks before c
  for (int w = 0; w < (c >> 6); ++w) rank += (std::size_t) __builtin_popcountll(m[w]);
  rank += (std::size_t) __builtin_popcountll(m[c >> 6] & ((std::uint64_t{1} << (c & 63)) - 1));
  return value_.data() + 3 * (std::size_t) W_ * (start_[r] + rank) + i % W_;
}

void ChunkedForce::set(int i, int j, int k, const double f[3])
{
  double *v = const_cast<double *>(slot(i, j, k));
  if (!v) throw std::logic_error("ChunkedForce::set outside the committed chunks");
  for (int d = 0; d < 3; ++d) v[d * W_] = f[d];
}

double ChunkedForce::get(int d, int i, int j, int k) const
{
  const double *v = slot(i, j, k);
  return v ? v[d * W_] : 0.0;
}

ForceChunks ChunkedForce::view() const
{
  ForceChunks v;
  if (!committed_ || chunks_ == 0) return v;
  v.words = words_;
  v.mask = mask_.data();
  v.start = start_.data();
  v.value = value_.data();
  return v;
}

}    // namespace bloodlb
