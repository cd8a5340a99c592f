#include "linalg/skinny_products.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(SNAPROM_NO_AVX512_KERNEL)
#define SNAPROM_SKINNY_AVX512 1
#include <immintrin.h>
#endif

namespace snaprom {

namespace {

#ifdef SNAPROM_SKINNY_AVX512
// Columns per panel: 4 zmm registers of 8 doubles. Wider blocks are done panel by panel.
constexpr Eigen::Index kPanel = 32;
// Register tile: kRows rows of Y in Y = A W, kRows columns of A in Z += Aᵀ Y, each × up to 4 zmm:
// 24 accumulators + 4 operands + 1 broadcast of the 32 zmm registers.
constexpr int kRows = 6;
constexpr int kPrefetchRows = 16;

// Row block: A_i (mb × n) is read by Y_i = A_i W and re-read from cache by Z += A_iᵀ Y_i.
Eigen::Index rowBlock(Eigen::Index n) {
  // ≈ 3 MB of A per block, a multiple of kRows in [48, 384] rows (measured best on the bench
  // machine between 64 and 384 rows at n = 500 and 2000, bench/README.md).
  const Eigen::Index target = (3 << 20) / (8 * std::max<Eigen::Index>(n, 1));
  return std::clamp<Eigen::Index>(target / kRows * kRows, 48, 384);
}

// Columns of A per block in Y = A W (W's block: 32 KB of the 48 KB L1 at 32 columns).
Eigen::Index colBlock() {
  return 128;
}

// Fixed number of row chunks with their own Z accumulators (independent of the thread count),
// at most 8 (load balance for up to 8 threads; each chunk's n × l accumulator is written, and
// first touched, once per pass) and at most 64 MB of accumulators.
Eigen::Index chunkCount(Eigen::Index blocks, Eigen::Index n, Eigen::Index lp) {
  const Eigen::Index cap = std::max<Eigen::Index>(1, (Eigen::Index(64) << 20) / (8 * n * lp));
  return std::clamp<Eigen::Index>(std::min<Eigen::Index>(blocks, 8), 1, cap);
}

#define SNAPROM_AVX512 __attribute__((target("avx512f")))

// The one micro-kernel of both products: I accumulator rows of NV zmm each,
//   O[i, 0:8NV] (+)= Σ_t B[t·bt + i·bi] · V[t·ldv + 0:8NV],   t < len,
// a broadcast of B times a row of V per FMA. Y_i = A_i W: B = A (bt = lda, bi = 1), V = W, t = j;
// Z += A_iᵀ Y_i: B = A (bt = 1, bi = lda), V = Y_i, t = r (Add).
template <int I, int NV, bool Add, bool Prefetch>
SNAPROM_AVX512 inline void broadcastFma(const double* B, Eigen::Index bt, Eigen::Index bi, Eigen::Index len,
                                        const double* V, Eigen::Index ldv, double* O, Eigen::Index ldo) {
  __m512d acc[I][NV];
  for (int i = 0; i < I; ++i)
    for (int v = 0; v < NV; ++v) acc[i][v] = _mm512_setzero_pd();
  for (Eigen::Index t = 0; t < len; ++t) {
    const double* b = B + t * bt;
    // Y = A W walks A across columns, which the hardware prefetchers do not follow: fetch the
    // line kPrefetchRows below in this column, which the tile after next reads (tiles step 6 < 8).
    if (Prefetch) _mm_prefetch(reinterpret_cast<const char*>(b + kPrefetchRows), _MM_HINT_T0);
    const double* w = V + t * ldv;
    __m512d wv[NV];
    for (int v = 0; v < NV; ++v) wv[v] = _mm512_loadu_pd(w + 8 * v);
    for (int i = 0; i < I; ++i) {
      const __m512d bb = _mm512_set1_pd(b[i * bi]);
      for (int v = 0; v < NV; ++v) acc[i][v] = _mm512_fmadd_pd(bb, wv[v], acc[i][v]);
    }
  }
  for (int i = 0; i < I; ++i)
    for (int v = 0; v < NV; ++v) {
      double* o = O + i * ldo + 8 * v;
      _mm512_storeu_pd(o, Add ? _mm512_add_pd(_mm512_loadu_pd(o), acc[i][v]) : acc[i][v]);
    }
}

using Kernel = void (*)(const double*, Eigen::Index, Eigen::Index, Eigen::Index, const double*, Eigen::Index,
                        double*, Eigen::Index);
// Tails of fewer than kRows rows / kCols columns, indexed by their count.
template <int NV, bool Add, bool Prefetch>
constexpr Kernel kTail[kRows] = {nullptr,
                                 broadcastFma<1, NV, Add, Prefetch>,
                                 broadcastFma<2, NV, Add, Prefetch>,
                                 broadcastFma<3, NV, Add, Prefetch>,
                                 broadcastFma<4, NV, Add, Prefetch>,
                                 broadcastFma<5, NV, Add, Prefetch>};

// Y (+)= A W over the mb rows at A and the len columns of this column block.
template <int NV, bool Add>
SNAPROM_AVX512 void rowsPass(const double* A, Eigen::Index lda, Eigen::Index mb, Eigen::Index len,
                             const double* W, Eigen::Index ldw, double* Y, Eigen::Index ldy) {
  Eigen::Index r = 0;
  for (; r + kRows <= mb; r += kRows)
    broadcastFma<kRows, NV, Add, true>(A + r, lda, 1, len, W, ldw, Y + r * ldy, ldy);
  if (r < mb) kTail<NV, Add, true>[mb - r](A + r, lda, 1, len, W, ldw, Y + r * ldy, ldy);
}

// Z (+)= A_iᵀ Y_i over the n columns at A.
template <int NV, bool Add>
SNAPROM_AVX512 void colsPass(const double* A, Eigen::Index lda, Eigen::Index mb, Eigen::Index n,
                             const double* Y, Eigen::Index ldy, double* Z, Eigen::Index ldz) {
  Eigen::Index j = 0;
  for (; j + kRows <= n; j += kRows)
    broadcastFma<kRows, NV, Add, false>(A + j * lda, 1, lda, mb, Y, ldy, Z + j * ldz, ldz);
  if (j < n) kTail<NV, Add, false>[n - j](A + j * lda, 1, lda, mb, Y, ldy, Z + j * ldz, ldz);
}

// One panel of one row block: Y_i = A_i W_p, then (when Z) Z_p = A_iᵀ Y_i for the first block
// of a chunk, Z_p += A_iᵀ Y_i for the others.
template <int NV>
SNAPROM_AVX512 void panel(const double* A, Eigen::Index lda, Eigen::Index mb, Eigen::Index n, const double* W,
                          Eigen::Index ldw, double* Y, Eigen::Index ldy, double* Z, Eigen::Index ldz,
                          bool first) {
  // Column blocks of kColBlock: W's rows stay in L1 across the row tiles.
  const Eigen::Index kc = colBlock();
  for (Eigen::Index jb = 0; jb < n; jb += kc) {
    const Eigen::Index len = std::min(kc, n - jb);
    if (jb == 0)
      rowsPass<NV, false>(A, lda, mb, len, W, ldw, Y, ldy);
    else
      rowsPass<NV, true>(A + jb * lda, lda, mb, len, W + jb * ldw, ldw, Y, ldy);
  }
  if (!Z) return;
  if (first)
    colsPass<NV, false>(A, lda, mb, n, Y, ldy, Z, ldz);
  else
    colsPass<NV, true>(A, lda, mb, n, Y, ldy, Z, ldz);
}

SNAPROM_AVX512 void panelDispatch(int nv, const double* A, Eigen::Index lda, Eigen::Index mb, Eigen::Index n,
                                  const double* W, Eigen::Index ldw, double* Y, Eigen::Index ldy, double* Z,
                                  Eigen::Index ldz, bool first) {
  switch (nv) {
    case 1:
      panel<1>(A, lda, mb, n, W, ldw, Y, ldy, Z, ldz, first);
      break;
    case 2:
      panel<2>(A, lda, mb, n, W, ldw, Y, ldy, Z, ldz, first);
      break;
    case 3:
      panel<3>(A, lda, mb, n, W, ldw, Y, ldy, Z, ldz, first);
      break;
    default:
      panel<4>(A, lda, mb, n, W, ldw, Y, ldy, Z, ldz, first);
      break;
  }
}
#endif  // SNAPROM_SKINNY_AVX512

}  // namespace

bool skinnyProductsAvailable() {
#ifdef SNAPROM_SKINNY_AVX512
  static const bool ok = [] {
    __builtin_cpu_init();  // safe also when first called from a static initialiser
    return __builtin_cpu_supports("avx512f") != 0;
  }();
  return ok;
#else
  return false;
#endif
}

void skinnyProducts(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& W,
                    Eigen::MatrixXd& Y, Eigen::MatrixXd* Z, SkinnyWorkspace* workspace) {
  const Eigen::Index m = A.rows(), n = A.cols(), l = W.cols();
  if (W.rows() != n)
    throw InputError("skinnyProducts: W has " + std::to_string(W.rows()) + " rows, A has " +
                     std::to_string(n) + " columns");
  Y.resize(m, l);
  if (Z) Z->resize(n, l);
  if (m == 0 || n == 0 || l == 0) {
    Y.setZero();
    if (Z) Z->setZero();
    return;
  }
  if (!skinnyProductsAvailable()) throw std::logic_error("skinnyProducts: no AVX-512F on this CPU");
#ifndef SNAPROM_SKINNY_AVX512
  (void)workspace;
#else
  const Eigen::Index lp = (l + 7) / 8 * 8;  // padded width: zero columns never mix into the others
  const Eigen::Index panels = (lp + kPanel - 1) / kPanel;
  SkinnyWorkspace local;
  SkinnyWorkspace& ws = workspace ? *workspace : local;
  ws.w.resize(static_cast<std::size_t>(n * lp));  // W row-major, zero padded
  double* Wr = ws.w.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index c = 0; c < l; ++c) Wr[j * lp + c] = W(j, c);
    for (Eigen::Index c = l; c < lp; ++c) Wr[j * lp + c] = 0.0;
  }
  const Eigen::Index mb = rowBlock(n);
  const Eigen::Index blocks = (m + mb - 1) / mb;
  const Eigen::Index chunks = Z ? chunkCount(blocks, n, lp) : blocks;
  if (Z) ws.z.resize(static_cast<std::size_t>(chunks * n * lp));
  const double* Zc = ws.z.data();
  const double* a = A.data();
  const Eigen::Index lda = A.outerStride();
#pragma omp parallel
  {
    std::vector<double> Yi(static_cast<std::size_t>(mb * lp));  // row-major Y of one row block
#pragma omp for schedule(dynamic, 1)
    for (Eigen::Index ch = 0; ch < chunks; ++ch) {
      double* zc = Z ? ws.z.data() + ch * n * lp : nullptr;
      const Eigen::Index b0 = ch * blocks / chunks, b1 = (ch + 1) * blocks / chunks;
      for (Eigen::Index b = b0; b < b1; ++b) {
        const Eigen::Index r0 = b * mb, rows = std::min(mb, m - r0);
        for (Eigen::Index p = 0; p < panels; ++p) {
          const Eigen::Index c0 = p * kPanel;
          const int nv = int(std::min(kPanel, lp - c0) / 8);
          panelDispatch(nv, a + r0, lda, rows, n, Wr + c0, lp, Yi.data() + c0, lp, zc ? zc + c0 : nullptr, lp,
                        b == b0);
        }
        // Row-major Y_i to column-major Y in blocks of 8 rows (8 cache lines of Y_i stay in L1).
        for (Eigen::Index rb = 0; rb < rows; rb += 8) {
          const Eigen::Index re = std::min(rows, rb + 8);
          for (Eigen::Index c = 0; c < l; ++c) {
            double* y = Y.data() + c * m + r0;
            for (Eigen::Index r = rb; r < re; ++r) y[r] = Yi[std::size_t(r * lp + c)];
          }
        }
      }
    }
    if (Z) {
#pragma omp for schedule(static)
      for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index c = 0; c < l; ++c) {
          double s = 0.0;
          for (Eigen::Index ch = 0; ch < chunks; ++ch) s += Zc[(ch * n + j) * lp + c];
          (*Z)(j, c) = s;
        }
    }
  }
#endif
}

}  // namespace snaprom
