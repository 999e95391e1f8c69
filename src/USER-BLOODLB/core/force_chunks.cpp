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
  row_dirty_.assign((std::size_t) ny * nz, 0);
  value_.clear();
  dirty_.clear();
  chunks_ = 0;
  committed_ = false;
}

void ChunkedForce::clear()
{
  for (std::size_t r : dirty_) {
    std::fill(mask_.begin() + r * words_, mask_.begin() + (r + 1) * words_, 0);
    row_dirty_[r] = 0;
  }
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
  if (!row_dirty_[r]) {
    row_dirty_[r] = 1;
    dirty_.push_back(r);
  }
  for (int c = i0 / W_; c <= (i1 - 1) / W_; ++c) m[c >> 6] |= std::uint64_t{1} << (c & 63);
}

void ChunkedForce::commit()
{
  // the row starts are a prefix sum over every row (ny*nz, not the lattice's nx*ny*nz)
  const std::size_t rows = (std::size_t) n_[1] * n_[2];
  std::size_t total = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    start_[r] = total;
    if (row_dirty_[r])
      for (int w = 0; w < words_; ++w) total += (std::size_t) __builtin_popcountll(mask_[r * words_ + w]);
  }
  start_[rows] = total;
  chunks_ = total;
  value_.assign(3 * (std::size_t) W_ * total, 0.0);
  committed_ = true;
}

void ChunkedForce::build(double *origin, std::ptrdiff_t sy, std::ptrdiff_t sz, const std::vector<int> &runs,
                         int xshift, double scale)
{
  clear();
  found_.clear();
  const std::size_t nr = runs.size() / 4;
  constexpr std::size_t AHEAD = 16;    // runs in flight: a few stencils' rows of cache misses
  auto row_ptr = [&](std::size_t r) {
    const int *run = &runs[4 * r];
    return origin + 3 * ((std::ptrdiff_t) (run[0] - xshift) + run[2] * sy + run[3] * sz);
  };
  for (std::size_t r = 0; r < nr; ++r) {
    if (r + AHEAD < nr) {
      const int *ahead = &runs[4 * (r + AHEAD)];
      const double *p = row_ptr(r + AHEAD);
      __builtin_prefetch(p);
      __builtin_prefetch(p + 3 * (ahead[1] - ahead[0]) - 1);
    }
    const int *run = &runs[4 * r];
    const int j = run[2], k = run[3];
    const int i0 = std::max(run[0] - xshift, 0), i1 = std::min(run[1] - xshift, n_[0]);
    if (i0 >= i1 || j < 0 || j >= n_[1] || k < 0 || k >= n_[2]) continue;
    const std::uint32_t row = (std::uint32_t) ((std::size_t) k * n_[1] + j);
    std::uint64_t *m = mask_.data() + (std::size_t) row * words_;
    double *node = origin + 3 * ((std::ptrdiff_t) i0 + j * sy + k * sz);
    for (int i = i0; i < i1; ++i, node += 3) {
      if (node[0] == 0.0 && node[1] == 0.0 && node[2] == 0.0) continue;
      const double f[3] = {node[0], node[1], node[2]};
      node[0] = node[1] = node[2] = 0.0;
      if (!row_dirty_[row]) {
        row_dirty_[row] = 1;
        dirty_.push_back(row);
      }
      const int c = i / W_;
      m[c >> 6] |= std::uint64_t{1} << (c & 63);
      found_.push_back({row, i, {f[0] * scale, f[1] * scale, f[2] * scale}});
    }
  }
  commit();
  for (const Found &n : found_) {
    const std::uint64_t *m = mask_.data() + (std::size_t) n.row * words_;
    const int c = n.i / W_;
    std::size_t rank = 0;    // the row's flagged chunks before c
    for (int w = 0; w < (c >> 6); ++w) rank += (std::size_t) __builtin_popcountll(m[w]);
    rank += (std::size_t) __builtin_popcountll(m[c >> 6] & ((std::uint64_t{1} << (c & 63)) - 1));
    double *v = value_.data() + 3 * (std::size_t) W_ * (start_[n.row] + rank) + n.i % W_;
    for (int d = 0; d < 3; ++d) v[d * W_] = n.f[d];
  }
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
