// The analysis array of the block LDLᵀ (block_ldl.h), shared by the analysis (block_ldl.cpp) and
// the numeric factorization and solves (block_ldl_factor.cpp).
//
// The analysis is one int array that describes itself: a header, then these arrays.
// - Positions are the rows in elimination order. perm[p] is position p's row of the matrix, and
//   pivot[p] says what p is: a primal or dual 1 × 1 pivot, or the first or second row of a 2 × 2.
// - A supernode s is the positions [start[s], start[s+1]) (whole pivots, never half a pair). Its
//   rows rows[rp[s] .. rp[s+1]) are sorted and begin with its own columns. super_of[p] is the
//   supernode of position p.
// - Supernode s keeps a dense, column-major panel of L of |rows| × width doubles, at lx[s] in the
//   factor, and a panel of L·D of the rows below its own columns, at wx[s].
// - slot[k] is where triplet k goes in the panels (its lower-triangle entry); row[k] and col[k]
//   are its 0-based indices, for products with the matrix itself.
//
// The factor (doubles): the L panels, the L·D panels, D⁻¹ (two per position: the diagonal and,
// at a pair's first row, the pair's off-diagonal entry), and a copy of the matrix values.
#pragma once

#include <cstddef>

namespace romopt::plugins::ipopt::kkt::layout {

constexpr int kMagic = 0x534C444C;  // "SLDL"
// kNz and kChecksum stay at 2 and 6: ma27_abi.cpp reads them.
enum Header {
  kMagicAt, kN, kNz, kSupers, kRows, kLx, kChecksum, kSize, kWx, kMaxRows, kMaxWidth, kPairing, kHeader
};
enum Pivot { kPrimalSingle = 0, kDualSingle = 1, kPairFirst = 2, kPairSecond = 3 };
constexpr int kWidthLimit = 64;  // columns of a supernode, at most

struct Offsets {
  int n, nz, ns, nrows, nlx, nwx;
  std::size_t perm, pivot, super_of, start, rp, rows, lx, wx, slot, row, col, size;
  explicit Offsets(const int* h) : Offsets(h[kN], h[kNz], h[kSupers], h[kRows], h[kLx], h[kWx]) {}
  Offsets(int n_, int nz_, int ns_, int nrows_, int nlx_, int nwx_)
      : n(n_), nz(nz_), ns(ns_), nrows(nrows_), nlx(nlx_), nwx(nwx_) {
    perm = kHeader;
    pivot = perm + n;
    super_of = pivot + n;
    start = super_of + n;
    rp = start + ns + 1;
    rows = rp + ns + 1;
    lx = rows + nrows;
    wx = lx + ns + 1;
    slot = wx + ns + 1;
    row = slot + nz;
    col = row + nz;
    size = col + nz;
  }
  // The factor's parts (offsets in doubles).
  std::size_t f_wx() const { return static_cast<std::size_t>(nlx); }
  std::size_t f_dinv() const { return f_wx() + nwx; }
  std::size_t f_matrix() const { return f_dinv() + 2 * static_cast<std::size_t>(n); }
  std::size_t f_size() const { return f_matrix() + nz; }
};

}  // namespace romopt::plugins::ipopt::kkt::layout
