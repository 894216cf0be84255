// AVX2 + FMA kernels (kernels.hpp). Compiled with -mavx2 -mfma (CMakeLists.txt): no Eigen here, see the header.
#include <immintrin.h>

#include <cmath>

#include "kernels.hpp"

namespace rclrc::kernels {

namespace {
// Lanes i + k with lo <= i + k < hi.
__m256i lanes(int i, int lo, int hi) noexcept {
  auto on = [&](int k) { return (i + k >= lo && i + k < hi) ? -1LL : 0LL; };
  return _mm256_setr_epi64x(on(0), on(1), on(2), on(3));
}

// out[t] = Σ_{i0 ≤ i < N} c[t][i] x[i] for four columns at once, sharing every load of x: four partial sums per
// column, added as (p0 + p1) + (p2 + p3), then the rows past the last whole vector one by one (a fixed order).
[[gnu::always_inline]] inline void dots4(const double* const c[4], const double* x, int i0, int N,
                                         double out[4]) noexcept {
  __m256d a[4] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd()};
  int i = i0;
  for (; i + 4 <= N; i += 4) {
    const __m256d xi = _mm256_loadu_pd(x + i);
    for (int t = 0; t < 4; ++t) a[t] = _mm256_fmadd_pd(_mm256_loadu_pd(c[t] + i), xi, a[t]);
  }
  alignas(32) double part[4][4];
  for (int t = 0; t < 4; ++t) _mm256_store_pd(part[t], a[t]);
  for (int t = 0; t < 4; ++t) {
    double d = (part[t][0] + part[t][1]) + (part[t][2] + part[t][3]);
    for (int r = i; r < N; ++r) d = std::fma(c[t][r], x[r], d);
    out[t] = d;
  }
}
}  // namespace

void syrkLowerAvx2(int N, int n, double alpha, const double* Phi, int ldp, double* C, int ldc) noexcept {
  // Φᵀ (N × n, column-major): column r is row r of Φ, contiguous. Columns of C go in pairs (j, j + 1) that share
  // every load of Φᵀ: 16 rows × 2 columns = 8 independent accumulators (enough to hide the FMA latency), each
  // element a fused chain over r = 0…n−1 in that order. The head block of a pair (its first 4 rows, across the
  // diagonal) writes its upper lanes back unchanged, and the last rows go through masked lanes: the values above
  // the diagonal stay as they were.
  alignas(32) double PT[kSyrkMaxScratch];
  for (int r = 0; r < n; ++r)
    for (int i = 0; i < N; ++i) PT[r * N + i] = Phi[i * ldp + r];
  double s0[kMaxRows], s1[kMaxRows];  // α Φ(r, j), α Φ(r, j + 1): broadcast from memory
  auto masked2 = [&](double* c0, double* c1, int i, __m256i m0, __m256i m1) {
    __m256d a = _mm256_maskload_pd(c0 + i, m0), b = _mm256_maskload_pd(c1 + i, m1);
    for (int r = 0; r < n; ++r) {
      const __m256d p = _mm256_maskload_pd(PT + r * N + i, m0);  // m1 ⊆ m0
      a = _mm256_fmadd_pd(_mm256_broadcast_sd(s0 + r), p, a);
      b = _mm256_fmadd_pd(_mm256_broadcast_sd(s1 + r), p, b);
    }
    _mm256_maskstore_pd(c0 + i, m0, a);
    _mm256_maskstore_pd(c1 + i, m1, b);
  };
  int j = 0;
  for (; j + 1 < N; j += 2) {
    double* c0 = C + static_cast<long>(j) * ldc;
    double* c1 = c0 + ldc;
    for (int r = 0; r < n; ++r) {
      s0[r] = alpha * Phi[static_cast<long>(j) * ldp + r];
      s1[r] = alpha * Phi[static_cast<long>(j + 1) * ldp + r];
    }
    // The first block starts at the pair's head row j & ~3: the lanes of its first vector above the diagonal
    // are blended back to their old values (full loads and stores: vmaskmov is slow on some CPUs).
    int i = j & ~3;
    const __m256d k0 = _mm256_castsi256_pd(lanes(i, j, N)), k1 = _mm256_castsi256_pd(lanes(i, j + 1, N));
    const int head = i;
    if (i + 4 > N) {  // the head block is also the tail
      masked2(c0, c1, i, lanes(i, j, N), lanes(i, j + 1, N));
      i += 4;
    }
    for (; i + 16 <= N; i += 16) {
      __m256d a0 = _mm256_loadu_pd(c0 + i), a1 = _mm256_loadu_pd(c0 + i + 4), a2 = _mm256_loadu_pd(c0 + i + 8),
              a3 = _mm256_loadu_pd(c0 + i + 12);
      __m256d b0 = _mm256_loadu_pd(c1 + i), b1 = _mm256_loadu_pd(c1 + i + 4), b2 = _mm256_loadu_pd(c1 + i + 8),
              b3 = _mm256_loadu_pd(c1 + i + 12);
      for (int r = 0; r < n; ++r) {
        const double* p = PT + r * N + i;
        const __m256d x0 = _mm256_broadcast_sd(s0 + r), x1 = _mm256_broadcast_sd(s1 + r);
        const __m256d p0 = _mm256_loadu_pd(p), p1 = _mm256_loadu_pd(p + 4), p2 = _mm256_loadu_pd(p + 8),
                      p3 = _mm256_loadu_pd(p + 12);
        a0 = _mm256_fmadd_pd(x0, p0, a0);
        a1 = _mm256_fmadd_pd(x0, p1, a1);
        a2 = _mm256_fmadd_pd(x0, p2, a2);
        a3 = _mm256_fmadd_pd(x0, p3, a3);
        b0 = _mm256_fmadd_pd(x1, p0, b0);
        b1 = _mm256_fmadd_pd(x1, p1, b1);
        b2 = _mm256_fmadd_pd(x1, p2, b2);
        b3 = _mm256_fmadd_pd(x1, p3, b3);
      }
      if (i == head) {
        a0 = _mm256_blendv_pd(_mm256_loadu_pd(c0 + i), a0, k0);
        b0 = _mm256_blendv_pd(_mm256_loadu_pd(c1 + i), b0, k1);
      }
      _mm256_storeu_pd(c0 + i, a0);
      _mm256_storeu_pd(c0 + i + 4, a1);
      _mm256_storeu_pd(c0 + i + 8, a2);
      _mm256_storeu_pd(c0 + i + 12, a3);
      _mm256_storeu_pd(c1 + i, b0);
      _mm256_storeu_pd(c1 + i + 4, b1);
      _mm256_storeu_pd(c1 + i + 8, b2);
      _mm256_storeu_pd(c1 + i + 12, b3);
    }
    for (; i + 4 <= N; i += 4) {
      __m256d a = _mm256_loadu_pd(c0 + i), b = _mm256_loadu_pd(c1 + i);
      for (int r = 0; r < n; ++r) {
        const __m256d p = _mm256_loadu_pd(PT + r * N + i);
        a = _mm256_fmadd_pd(_mm256_broadcast_sd(s0 + r), p, a);
        b = _mm256_fmadd_pd(_mm256_broadcast_sd(s1 + r), p, b);
      }
      if (i == head) {
        a = _mm256_blendv_pd(_mm256_loadu_pd(c0 + i), a, k0);
        b = _mm256_blendv_pd(_mm256_loadu_pd(c1 + i), b, k1);
      }
      _mm256_storeu_pd(c0 + i, a);
      _mm256_storeu_pd(c1 + i, b);
    }
    if (i < N) {  // the last rows
      const __m256i m = lanes(i, i, N);
      masked2(c0, c1, i, m, m);
    }
  }
  if (j < N) {  // the last column of an odd N: from its diagonal on
    double* c0 = C + static_cast<long>(j) * ldc;
    for (int r = 0; r < n; ++r) s0[r] = alpha * Phi[static_cast<long>(j) * ldp + r];
    for (int i = j & ~3; i < N; i += 4) {
      const __m256i m = lanes(i, j, N);
      __m256d a = _mm256_maskload_pd(c0 + i, m);
      for (int r = 0; r < n; ++r)
        a = _mm256_fmadd_pd(_mm256_broadcast_sd(s0 + r), _mm256_maskload_pd(PT + r * N + i, m), a);
      _mm256_maskstore_pd(c0 + i, m, a);
    }
  }
}

void cholSolveAvx2(int N, const double* L, int ldl, const double* inv_diag, double* b) noexcept {
  // Blocks of 4 columns: the short serial chain (a 4 × 4 triangle with the block's reciprocal diagonal, kept by the
  // factor) is separated from the long, independent vector work (a
  // rank-4 update below the block going forward, four dot products sharing their loads of x going backward), so
  // the solve makes N/4 passes over b instead of N and has no division on its dependency chain.
  auto col = [L, ldl](int j) { return L + static_cast<long>(j) * ldl; };
  // Forward, L y = b.
  for (int j0 = 0; j0 < N; j0 += 4) {
    const int jb = N - j0 < 4 ? N - j0 : 4;
    const double* inv = inv_diag + j0;
    double y[4] = {0.0, 0.0, 0.0, 0.0};
    for (int k = 0; k < jb; ++k) {  // y_j = (b_j − Σ_{p<k} y_p L_{j, j0+p}) / L_jj
      const int j = j0 + k;
      double v = b[j];
      for (int p = 0; p < k; ++p) v = std::fma(-y[p], col(j0 + p)[j], v);
      y[k] = v * inv[k];
      b[j] = y[k];
    }
    if (jb < 4) break;  // the last block: nothing below it
    const double *l0 = col(j0), *l1 = col(j0 + 1), *l2 = col(j0 + 2), *l3 = col(j0 + 3);
    const __m256d y0 = _mm256_set1_pd(-y[0]), y1 = _mm256_set1_pd(-y[1]), y2 = _mm256_set1_pd(-y[2]),
                  y3 = _mm256_set1_pd(-y[3]);
    int i = j0 + 4;
    for (; i + 4 <= N; i += 4) {
      __m256d a = _mm256_loadu_pd(b + i);
      a = _mm256_fmadd_pd(y0, _mm256_loadu_pd(l0 + i), a);
      a = _mm256_fmadd_pd(y1, _mm256_loadu_pd(l1 + i), a);
      a = _mm256_fmadd_pd(y2, _mm256_loadu_pd(l2 + i), a);
      a = _mm256_fmadd_pd(y3, _mm256_loadu_pd(l3 + i), a);
      _mm256_storeu_pd(b + i, a);
    }
    for (; i < N; ++i)
      b[i] = std::fma(-y[3], l3[i], std::fma(-y[2], l2[i], std::fma(-y[1], l1[i], std::fma(-y[0], l0[i], b[i]))));
  }
  // Backward, Lᵀ x = y: x_j = (y_j − Σ_{i>j} L_ij x_i) / L_jj, blocks from the last one up.
  for (int j0 = (N - 1) / 4 * 4; j0 >= 0; j0 -= 4) {
    const int jb = N - j0 < 4 ? N - j0 : 4;
    const double* inv = inv_diag + j0;
    double dot[4] = {0.0, 0.0, 0.0, 0.0};
    if (jb == 4) {  // Σ_{i ≥ j0+4} L_{i, j0+k} x_i for the four columns at once (one load of x each)
      const double* const l[4] = {col(j0), col(j0 + 1), col(j0 + 2), col(j0 + 3)};
      dots4(l, b, j0 + 4, N, dot);
    }
    for (int k = jb - 1; k >= 0; --k) {  // the block's own triangle, bottom up
      const int j = j0 + k;
      const double* l = col(j);
      double v = b[j] - dot[k];
      for (int p = k + 1; p < jb; ++p) v = std::fma(-l[j0 + p], b[j0 + p], v);
      b[j] = v * inv[k];
    }
  }
}

void lowerInverseColumnsAvx2(int N, const double* L, int ldl, const double* inv_diag, int c0, int c1, double* Z,
                             int ldz) noexcept {
  // Columns c … c + 7 at a time, right-looking: row p of the block is final once the columns before p have
  // been subtracted from it; it is scaled by 1 / L(p, p) and then subtracted from the rows below, the 8 column
  // updates sharing every load of L(:, p). Above its diagonal a column is 0, so its updates add exact zeros.
  for (int c = c0; c < c1; c += 8) {
    const int cb = c1 - c < 8 ? c1 - c : 8;
    double* z[8];
    for (int t = 0; t < cb; ++t) {
      z[t] = Z + static_cast<long>(c + t) * ldz;
      for (int i = 0; i < N; ++i) z[t][i] = i == c + t ? 1.0 : 0.0;
    }
    for (int p = c; p < N; ++p) {
      __m256d zp[8];
      double zs[8];
      for (int t = 0; t < cb; ++t) {
        zs[t] = z[t][p] * inv_diag[p];
        z[t][p] = zs[t];
        zp[t] = _mm256_set1_pd(-zs[t]);
      }
      const double* l = L + static_cast<long>(p) * ldl;
      int i = p + 1;
      for (; i + 4 <= N; i += 4) {
        const __m256d li = _mm256_loadu_pd(l + i);
        for (int t = 0; t < cb; ++t)
          _mm256_storeu_pd(z[t] + i, _mm256_fmadd_pd(zp[t], li, _mm256_loadu_pd(z[t] + i)));
      }
      for (; i < N; ++i)
        for (int t = 0; t < cb; ++t) z[t][i] = std::fma(-zs[t], l[i], z[t][i]);
    }
  }
}

namespace {
// y(i0 … i0 + 4NV − 1) = Σ_{k ≤ i} Z(i, k) b_k: NV accumulators, a compile-time count (with a run-time one,
// the solve for N = 64 took about 40 ns more in a throwaway loop; 0.51 µs before this and dots4 inlined, 0.38–0.43
// after). The columns k < i0 in full; in the chunk's own triangle, the four columns i0 + 4g … i0 + 4g + 3 skip
// vectors v < g, whose rows lie above the diagonal: those were exact zeros, fma(0, b_k, a) = a (a is never −0,
// starting from +0), so each row's chain is the same, a third fewer multiply-adds for N = 64.
template <int NV>
inline void lowerInverseRows(int i0, const double* Z, int ldz, const double* b, double* y) noexcept {
  __m256d acc[NV];
  for (int v = 0; v < NV; ++v) acc[v] = _mm256_setzero_pd();
  for (int k = 0; k < i0; ++k) {
    const __m256d bk = _mm256_set1_pd(b[k]);
    const double* zk = Z + static_cast<long>(k) * ldz + i0;
    for (int v = 0; v < NV; ++v) acc[v] = _mm256_fmadd_pd(_mm256_loadu_pd(zk + 4 * v), bk, acc[v]);
  }
#pragma GCC unroll 8
  for (int g = 0; g < NV; ++g) {
#pragma GCC unroll 4
    for (int t = 0; t < 4; ++t) {
      const int k = i0 + 4 * g + t;
      const __m256d bk = _mm256_set1_pd(b[k]);
      const double* zk = Z + static_cast<long>(k) * ldz + i0;
#pragma GCC unroll 8
      for (int v = g; v < NV; ++v) acc[v] = _mm256_fmadd_pd(_mm256_loadu_pd(zk + 4 * v), bk, acc[v]);
    }
  }
  for (int v = 0; v < NV; ++v) _mm256_storeu_pd(y + i0 + 4 * v, acc[v]);
}
}  // namespace

void lowerInverseSolveAvx2(int N, const double* Z, int ldz, double* b) noexcept {
  // y = Z b, the rows in chunks of 32 (8 accumulators, the columns k ≤ each vector's last row), then x = Zᵀ y,
  // four columns at a time sharing their loads of y (four partial sums each, added in a fixed order). No element
  // waits for another: two mat-vecs instead of two substitutions.
  double y[kMaxInverseN];
  int i0 = 0;
  for (; i0 + 4 <= N; i0 += 32) {
    const int nv = (N - i0) / 4 < 8 ? (N - i0) / 4 : 8;  // whole vectors in this chunk
    const int kend = i0 + 4 * nv;
    switch (nv) {
      case 8: lowerInverseRows<8>(i0, Z, ldz, b, y); break;
      case 7: lowerInverseRows<7>(i0, Z, ldz, b, y); break;
      case 6: lowerInverseRows<6>(i0, Z, ldz, b, y); break;
      case 5: lowerInverseRows<5>(i0, Z, ldz, b, y); break;
      case 4: lowerInverseRows<4>(i0, Z, ldz, b, y); break;
      case 3: lowerInverseRows<3>(i0, Z, ldz, b, y); break;
      case 2: lowerInverseRows<2>(i0, Z, ldz, b, y); break;
      default: lowerInverseRows<1>(i0, Z, ldz, b, y); break;
    }
    if (nv < 8) {
      i0 = kend;
      break;
    }
  }
  for (int i = i0; i < N; ++i) {  // the last rows (N mod 4)
    double a = 0.0;
    for (int k = 0; k <= i; ++k) a = std::fma(Z[static_cast<long>(k) * ldz + i], b[k], a);
    y[i] = a;
  }
  for (int k0 = 0; k0 < N; k0 += 4) {  // columns past N (the last block) are column k0 again, their sums unused
    const int kb = N - k0 < 4 ? N - k0 : 4;
    const double* z[4];
    for (int t = 0; t < 4; ++t) z[t] = Z + static_cast<long>(t < kb ? k0 + t : k0) * ldz;
    double d[4];
    dots4(z, y, k0, N, d);
    for (int t = 0; t < kb; ++t) b[k0 + t] = d[t];
  }
}


namespace {
// Rows i … i + 4V − 1 of the panel columns c … c + CB − 1: L(r, c + t) −= Σ_{k<K} L(r, k) L(c + t, k), each
// element one fused chain over k = 0…K−1 in that order; the loads of L(:, k) are shared by the CB columns.
template <int CB, int V>
inline void panelTile(int K, int c, int i, double* L, long ldl) noexcept {
  __m256d acc[CB][V];
  for (int t = 0; t < CB; ++t)
    for (int v = 0; v < V; ++v) acc[t][v] = _mm256_loadu_pd(L + (c + t) * ldl + i + 4 * v);
  for (int k = 0; k < K; ++k) {
    const double* a = L + k * ldl;
    __m256d av[V];
    for (int v = 0; v < V; ++v) av[v] = _mm256_loadu_pd(a + i + 4 * v);
    for (int t = 0; t < CB; ++t) {
      const __m256d b = _mm256_broadcast_sd(a + c + t);
      for (int v = 0; v < V; ++v) acc[t][v] = _mm256_fnmadd_pd(av[v], b, acc[t][v]);
    }
  }
  for (int t = 0; t < CB; ++t)
    for (int v = 0; v < V; ++v) _mm256_storeu_pd(L + (c + t) * ldl + i + 4 * v, acc[t][v]);
}

// The same for the last rows (fewer than 4), through masked lanes.
template <int CB>
inline void panelTail(int K, int c, int i, __m256i m, double* L, long ldl) noexcept {
  __m256d acc[CB];
  for (int t = 0; t < CB; ++t) acc[t] = _mm256_maskload_pd(L + (c + t) * ldl + i, m);
  for (int k = 0; k < K; ++k) {
    const double* a = L + k * ldl;
    const __m256d av = _mm256_maskload_pd(a + i, m);
    for (int t = 0; t < CB; ++t) acc[t] = _mm256_fnmadd_pd(av, _mm256_broadcast_sd(a + c + t), acc[t]);
  }
  for (int t = 0; t < CB; ++t) _mm256_maskstore_pd(L + (c + t) * ldl + i, m, acc[t]);
}

template <int CB>
void panelColumns(int N, int j, int c, double* L, long ldl) noexcept {
  int i = j;
  for (; i + 8 <= N; i += 8) panelTile<CB, 2>(j, c, i, L, ldl);
  for (; i + 4 <= N; i += 4) panelTile<CB, 1>(j, c, i, L, ldl);
  if (i < N) panelTail<CB>(j, c, i, lanes(i, i, N), L, ldl);
}
}  // namespace

void cholPanelUpdateAvx2(int N, int j, int b, double* L, int ldl) noexcept {
  // Tiles of 8 rows × 4 columns (8 accumulators): per k two loads of L(:, k) and four broadcasts feed 8 FMAs.
  for (int c = j; c < j + b; c += 4) {
    switch (j + b - c) {
      case 1: panelColumns<1>(N, j, c, L, ldl); break;
      case 2: panelColumns<2>(N, j, c, L, ldl); break;
      case 3: panelColumns<3>(N, j, c, L, ldl); break;
      default: panelColumns<4>(N, j, c, L, ldl); break;
    }
  }
}

void cholPanelSolveAvx2(int N, int j, int b, double* L, int ldl) noexcept {
  // X L_Dᵀ = A for the rows r ≥ j + b, four rows per vector: x_c = (a_c − Σ_{p<c} x_p L_D(c, p)) / L_D(c, c),
  // the columns in order, the block's rows kept in registers.
  const long ld = ldl;
  const double* D = L + j * ld + j;  // L_D(c, p) = D[p * ld + c]
  auto solveRows = [&](int r, __m256i m, bool full) {
    __m256d x[kMaxPanel];
    for (int c = 0; c < b; ++c) {
      double* col = L + (j + c) * ld + r;
      __m256d v = full ? _mm256_loadu_pd(col) : _mm256_maskload_pd(col, m);
      for (int p = 0; p < c; ++p) v = _mm256_fnmadd_pd(x[p], _mm256_broadcast_sd(D + p * ld + c), v);
      x[c] = _mm256_div_pd(v, _mm256_broadcast_sd(D + c * ld + c));
      if (full) _mm256_storeu_pd(col, x[c]);
      else _mm256_maskstore_pd(col, m, x[c]);
    }
  };
  int r = j + b;
  const __m256i all = _mm256_set1_epi64x(-1);
  for (; r + 4 <= N; r += 4) solveRows(r, all, true);
  if (r < N) solveRows(r, lanes(r, r, N), false);
}


void compensatedShiftAvx2(int m, double* s, double* e, double* se, double* slot, double* block,
                          bool remove) noexcept {
  // The generic variant's TwoSum, four lanes at a time: the same adds and subtracts, hence the same bits.
  auto add = [](__m256d& sk, __m256d& ek, __m256d x) {
    const __m256d t = _mm256_add_pd(sk, x);
    const __m256d bp = _mm256_sub_pd(t, sk);
    ek = _mm256_add_pd(ek, _mm256_add_pd(_mm256_sub_pd(sk, _mm256_sub_pd(t, bp)), _mm256_sub_pd(x, bp)));
    sk = t;
  };
  const __m256d neg = _mm256_set1_pd(-0.0);
  int k = 0;
  for (; k + 4 <= m; k += 4) {
    __m256d sv = _mm256_loadu_pd(s + k), ev = _mm256_loadu_pd(e + k);
    const __m256d b = _mm256_loadu_pd(block + k);
    if (remove) add(sv, ev, _mm256_xor_pd(_mm256_loadu_pd(slot + k), neg));
    add(sv, ev, b);
    _mm256_storeu_pd(slot + k, b);
    _mm256_storeu_pd(block + k, _mm256_setzero_pd());
    _mm256_storeu_pd(s + k, sv);
    _mm256_storeu_pd(e + k, ev);
    _mm256_storeu_pd(se + k, _mm256_add_pd(sv, ev));
  }
  if (k < m)  // the tail: the generic variant's scalar loop, the same operations
    compensatedShiftGeneric(m - k, s + k, e + k, se + k, slot + k, block + k, remove);
}

namespace {
// Column by column: y(j) += A(j:N, j) · x(j:N) (the diagonal and the lower part, four partial sums), and
// y(j+1:N) += A(j+1:N, j) x_j (the upper part, by symmetry).
inline void symvLower(int N, const double* A, int lda, const double* x, double* y) noexcept {
  for (int i = 0; i < N; ++i) y[i] = 0.0;
  for (int j = 0; j < N; ++j) {
    const double* a = A + static_cast<long>(j) * lda;
    const double xj = x[j];
    double dot = a[j] * xj;
    int i = j + 1;
    // scalar head up to a multiple of 4
    for (; i < N && (i & 3); ++i) {
      const double aij = a[i];
      dot = std::fma(aij, x[i], dot);
      y[i] = std::fma(aij, xj, y[i]);
    }
    __m256d acc = _mm256_setzero_pd();
    const __m256d xv = _mm256_set1_pd(xj);
    for (; i + 4 <= N; i += 4) {
      const __m256d av = _mm256_loadu_pd(a + i);
      acc = _mm256_fmadd_pd(av, _mm256_loadu_pd(x + i), acc);
      _mm256_storeu_pd(y + i, _mm256_fmadd_pd(av, xv, _mm256_loadu_pd(y + i)));
    }
    alignas(32) double part[4];
    _mm256_store_pd(part, acc);
    double tail = 0.0;
    for (; i < N; ++i) {
      const double aij = a[i];
      tail = std::fma(aij, x[i], tail);
      y[i] = std::fma(aij, xj, y[i]);
    }
    y[j] += dot + ((part[0] + part[1]) + (part[2] + part[3]) + tail);
  }
}
}  // namespace

void symvLowerAvx2(int N, const double* A, int lda, const double* x, double* y) noexcept {
  symvLower(N, A, lda, x, y);
}

}  // namespace rclrc::kernels
