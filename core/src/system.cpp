// The system and its force evaluation (see wetdem/system.hpp).
#include "wetdem/system.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512DQ__) && defined(__AVX512BW__)
#include <immintrin.h>
#define WETDEM_AVX512 1
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
// GCC 12 warns about _mm512_undefined_pd() inside its own intrinsics (PR 105593).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#endif

#ifdef _OPENMP
#include <omp.h>
#endif

namespace wetdem {

/// Pairs of the store per chunk.  Chunk boundaries are fixed (independent of
/// the thread count), which makes the chunk reductions deterministic.
static constexpr std::size_t kChunk = 128;
static_assert(kChunk <= kMaxBatch, "a chunk must fit in one batch");

// Each phase of the force loop is a function of its own (kept out of line, so
// that a profile shows where the time goes and the compiler keeps each loop
// small).
#if defined(__GNUC__)
#define WETDEM_PHASE __attribute__((noinline))
#else
#define WETDEM_PHASE
#endif

namespace {

/// Raw pointers and constants of one force evaluation (set once per call of
/// compute_forces; the phases read them through a const reference).
struct Kernel {
  // grains
  const double *sx, *sy, *sz, *rad, *mass, *vx, *vy, *vz, *wx, *wy, *wz;
  // store: identity, state, history, results
  const std::uint32_t *ci, *cj;
  const std::int8_t *shx, *shy, *shz;
  std::uint8_t* state;
  double* const* hist;
  std::size_t ncol, npairs;
  double *Cfx, *Cfy, *Cfz, *Cfn, *Ctix, *Ctiy, *Ctiz, *Ctjx, *Ctjy, *Ctjz;
  // cell and step
  double L0, L1, L2, e0, e1, e2, range, dt;
  bool vector_path;  // System::vector_path and compiled in
};

/// One batch-local history column (contact_batch.hpp: hist[c][k]).
struct alignas(kBatchAlign) HistColumn {
  double v[kChunk];
};

/// Per-thread buffers: one chunk, then one batch.  The batch arrays written
/// by the compaction have 8 spare entries (it stores whole vectors).
constexpr std::size_t kPad = kChunk + 8;
struct ChunkScratch {
  // -- the chunk, by position q in it (reach test) --
  alignas(64) double qdx[kChunk], qdy[kChunk], qdz[kChunk], qr2[kChunk], qRa[kChunk], qRb[kChunk];
  alignas(64) std::uint64_t qin[kChunk];  // chunk pair q is within reach (0 or 1)
  // -- the batch (contact_batch.hpp); Ra, Rb: radii of i and j --
  alignas(64) std::uint32_t pair[kPad], i[kPad], j[kPad];
  alignas(64) double nx[kPad], ny[kPad], nz[kPad], r[kPad], Ra[kPad], Rb[kPad];
  alignas(64) double h[kChunk], Rstar[kChunk], mstar[kChunk], inv_mstar[kChunk];
  alignas(64) double li[kChunk], lj[kChunk], rmin[kChunk];
  alignas(64) double dvx[kChunk], dvy[kChunk], dvz[kChunk], hdot[kChunk], vcx[kChunk], vcy[kChunk], vcz[kChunk];
  alignas(64) double wrx[kChunk], wry[kChunk], wrz[kChunk], wmx[kChunk], wmy[kChunk], wmz[kChunk];
  alignas(64) double fn_elastic[kChunk], kn[kChunk], k_step[kChunk], fn[kChunk], ftx[kChunk], fty[kChunk], ftz[kChunk];
  alignas(64) double mx[kChunk], my[kChunk], mz[kChunk];
  alignas(64) std::uint64_t flags[kChunk];
  // -- pair results --
  alignas(64) double Fx[kChunk], Fy[kChunk], Fz[kChunk], tix[kChunk], tiy[kChunk], tiz[kChunk];
  alignas(64) double tjx[kChunk], tjy[kChunk], tjz[kChunk], bx[kChunk], by[kChunk], bz[kChunk], ov[kChunk];
  // -- batch-local history: column c of the store is hist[c]; law l sees law_hist[l] --
  std::vector<HistColumn> hist;
  std::vector<std::vector<double*>> law_hist;
  ContactBatch batch;
};

/// 1a. Branch vector and reach test of every pair of the chunk.
[[maybe_unused]] WETDEM_PHASE void reach_test(const Kernel& K, ChunkScratch& s, std::size_t p0, std::size_t m) {
  const double L0 = K.L0, L1 = K.L1, L2 = K.L2, range = K.range;
  const double* __restrict sx = K.sx;
  const double* __restrict sy = K.sy;
  const double* __restrict sz = K.sz;
  const double* __restrict rad = K.rad;
  const std::uint32_t* __restrict ci = K.ci + p0;
  const std::uint32_t* __restrict cj = K.cj + p0;
  const std::int8_t* __restrict shx = K.shx + p0;
  const std::int8_t* __restrict shy = K.shy + p0;
  const std::int8_t* __restrict shz = K.shz + p0;
  double* __restrict qdx = s.qdx;
  double* __restrict qdy = s.qdy;
  double* __restrict qdz = s.qdz;
  double* __restrict qr2 = s.qr2;
  double* __restrict qRa = s.qRa;
  double* __restrict qRb = s.qRb;
  std::uint64_t* __restrict qin = s.qin;
#pragma omp simd
  for (std::size_t q = 0; q < m; ++q) {
    const std::uint32_t a = ci[q], b = cj[q];
    const double dx = L0 * (sx[b] + shx[q] - sx[a]);
    const double dy = L1 * (sy[b] + shy[q] - sy[a]);
    const double dz = L2 * (sz[b] + shz[q] - sz[a]);
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double Ra = rad[a], Rb = rad[b];
    const double reach = Ra + Rb + range;
    qdx[q] = dx;
    qdy[q] = dy;
    qdz[q] = dz;
    qr2[q] = r2;
    qRa[q] = Ra;
    qRb[q] = Rb;
    qin[q] = r2 < reach * reach;
  }
}

/// A pair that has left the reach of every law loses its history and results.
void drop_pair(const Kernel& K, std::size_t p) {
  for (std::size_t c = 0; c < K.ncol; ++c) K.hist[c][p] = 0.0;
  K.Cfx[p] = K.Cfy[p] = K.Cfz[p] = K.Cfn[p] = 0.0;
  K.Ctix[p] = K.Ctiy[p] = K.Ctiz[p] = K.Ctjx[p] = K.Ctjy[p] = K.Ctjz[p] = 0.0;
  K.state[p] = 0;
}

/// 1b. The pairs within reach, in pair order, into the batch arrays (pair, i,
/// j, branch vector in nx/ny/nz, r² in r, radii); returns their number
/// (pad_batch() then sets the padding up to a multiple of 16 to pair p0).
/// Portable version: the reach test (1a) as a simd loop, then a branch-free
/// scalar compaction (every pair is written, the count advances only for
/// those within reach).
[[maybe_unused]] WETDEM_PHASE std::size_t compact(const Kernel& K, ChunkScratch& s, std::size_t p0, std::size_t m) {
  const std::uint32_t* __restrict ci = K.ci + p0;
  const std::uint32_t* __restrict cj = K.cj + p0;
  const std::uint8_t* __restrict state = K.state + p0;
  std::size_t n = 0;
  for (std::size_t q = 0; q < m; ++q) {
    s.pair[n] = static_cast<std::uint32_t>(p0 + q);
    s.i[n] = ci[q];
    s.j[n] = cj[q];
    s.nx[n] = s.qdx[q];
    s.ny[n] = s.qdy[q];
    s.nz[n] = s.qdz[q];
    s.r[n] = s.qr2[q];
    s.Ra[n] = s.qRa[q];
    s.Rb[n] = s.qRb[q];
    n += s.qin[q];
    if ((s.qin[q] ^ 1u) & state[q] & kInRange) drop_pair(K, p0 + q);
  }
  return n;
}

#if WETDEM_AVX512
/// 1a + 1b with AVX-512, 8 pairs at a time: the grains' positions and radii
/// loaded one by one (cheaper than a hardware gather on AMD Zen), the reach
/// test, and each batch array compressed in a register and stored whole (the
/// spare entries take the overhang).  Same arithmetic as reach_test().
WETDEM_PHASE std::size_t reach_compact_avx512(const Kernel& K, ChunkScratch& s, std::size_t p0, std::size_t m) {
  const double* __restrict sx = K.sx;
  const double* __restrict sy = K.sy;
  const double* __restrict sz = K.sz;
  const double* __restrict rad = K.rad;
  const std::uint32_t* __restrict ci = K.ci + p0;
  const std::uint32_t* __restrict cj = K.cj + p0;
  const std::int8_t* __restrict shx = K.shx + p0;
  const std::int8_t* __restrict shy = K.shy + p0;
  const std::int8_t* __restrict shz = K.shz + p0;
  const std::uint8_t* __restrict state = K.state + p0;
  const __m512d L0 = _mm512_set1_pd(K.L0), L1 = _mm512_set1_pd(K.L1), L2 = _mm512_set1_pd(K.L2);
  const __m512d range = _mm512_set1_pd(K.range);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::size_t n = 0;
  for (std::size_t q = 0; q < m; q += 8) {
    const unsigned left = static_cast<unsigned>(m - q);
    const __mmask8 valid = static_cast<__mmask8>(left >= 8 ? 0xffu : (1u << left) - 1u);
    std::uint32_t a[8], b[8];
    for (unsigned l = 0; l < 8; ++l) {  // past the end of the store: pair q (its data unused)
      const std::size_t ql = q + (l < left ? l : 0);
      a[l] = ci[ql];
      b[l] = cj[ql];
    }
#define WETDEM_G(arr, ix) \
  _mm512_set_pd(arr[ix[7]], arr[ix[6]], arr[ix[5]], arr[ix[4]], arr[ix[3]], arr[ix[2]], arr[ix[1]], arr[ix[0]])
    const __m512d sxa = WETDEM_G(sx, a), sxb = WETDEM_G(sx, b);
    const __m512d sya = WETDEM_G(sy, a), syb = WETDEM_G(sy, b);
    const __m512d sza = WETDEM_G(sz, a), szb = WETDEM_G(sz, b);
    const __m512d Ra = WETDEM_G(rad, a), Rb = WETDEM_G(rad, b);
#undef WETDEM_G
    const __m512d hx = _mm512_cvtepi64_pd(_mm512_maskz_cvtepi8_epi64(valid, _mm_maskz_loadu_epi8(valid, shx + q)));
    const __m512d hy = _mm512_cvtepi64_pd(_mm512_maskz_cvtepi8_epi64(valid, _mm_maskz_loadu_epi8(valid, shy + q)));
    const __m512d hz = _mm512_cvtepi64_pd(_mm512_maskz_cvtepi8_epi64(valid, _mm_maskz_loadu_epi8(valid, shz + q)));
    // The expressions of reach_test, with the vector operators (so that the
    // compiler contracts them into FMAs exactly as it does the scalar code).
    const __m512d dx = L0 * (sxb + hx - sxa);
    const __m512d dy = L1 * (syb + hy - sya);
    const __m512d dz = L2 * (szb + hz - sza);
    const __m512d r2 = dx * dx + dy * dy + dz * dz;
    const __m512d reach = Ra + Rb + range;
    const __mmask8 k = _mm512_mask_cmp_pd_mask(valid, r2, reach * reach, _CMP_LT_OQ);
    // left the reach: dropped (rare)
    const __mmask8 was = _mm512_mask_test_epi64_mask(
        valid, _mm512_maskz_cvtepu8_epi64(valid, _mm_maskz_loadu_epi8(valid, state + q)), _mm512_set1_epi64(kInRange));
    if (__mmask8 drop = was & static_cast<__mmask8>(~k))
      for (unsigned l = 0; l < 8; ++l)
        if (drop & (1u << l)) drop_pair(K, p0 + q + l);
    const __m256i pq = _mm256_add_epi32(lane, _mm256_set1_epi32(static_cast<int>(p0 + q)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(s.pair + n), _mm256_maskz_compress_epi32(k, pq));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(s.i + n),
                        _mm256_maskz_compress_epi32(k, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a))));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(s.j + n),
                        _mm256_maskz_compress_epi32(k, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b))));
    _mm512_storeu_pd(s.nx + n, _mm512_maskz_compress_pd(k, dx));
    _mm512_storeu_pd(s.ny + n, _mm512_maskz_compress_pd(k, dy));
    _mm512_storeu_pd(s.nz + n, _mm512_maskz_compress_pd(k, dz));
    _mm512_storeu_pd(s.r + n, _mm512_maskz_compress_pd(k, r2));
    _mm512_storeu_pd(s.Ra + n, _mm512_maskz_compress_pd(k, Ra));
    _mm512_storeu_pd(s.Rb + n, _mm512_maskz_compress_pd(k, Rb));
    n += static_cast<std::size_t>(__builtin_popcount(k));
  }
  return n;
}
#endif

/// The padding of the batch up to a multiple of 16: pair p0, grain 0.
void pad_batch(ChunkScratch& s, std::size_t p0, std::size_t n) {
  const std::size_t n16 = std::min((n + 15) & ~std::size_t(15), kChunk);
  for (std::size_t k = n; k < n16; ++k) {
    s.pair[k] = static_cast<std::uint32_t>(p0);
    s.i[k] = s.j[k] = 0;
    s.nx[k] = s.ny[k] = s.nz[k] = s.r[k] = s.Ra[k] = s.Rb[k] = 1.0;
  }
}

/// 2. Geometry and kinematics of the batch; accumulators zeroed.
[[maybe_unused]] WETDEM_PHASE void geometry(const Kernel& K, ChunkScratch& s, std::size_t n) {
  const double e0 = K.e0, e1 = K.e1, e2 = K.e2;
  const double* __restrict mass = K.mass;
  const double* __restrict vx = K.vx;
  const double* __restrict vy = K.vy;
  const double* __restrict vz = K.vz;
  const double* __restrict wx = K.wx;
  const double* __restrict wy = K.wy;
  const double* __restrict wz = K.wz;
  const std::uint32_t* __restrict bi = s.i;
  const std::uint32_t* __restrict bj = s.j;
  const double* __restrict bRa = s.Ra;
  const double* __restrict bRb = s.Rb;
  double* __restrict bnx = s.nx;
  double* __restrict bny = s.ny;
  double* __restrict bnz = s.nz;
  double* __restrict br = s.r;
  double* __restrict bh = s.h;
  double* __restrict bRstar = s.Rstar;
  double* __restrict bmstar = s.mstar;
  double* __restrict binvm = s.inv_mstar;
  double* __restrict bli = s.li;
  double* __restrict blj = s.lj;
  double* __restrict brmin = s.rmin;
  double* __restrict bdvx = s.dvx;
  double* __restrict bdvy = s.dvy;
  double* __restrict bdvz = s.dvz;
  double* __restrict bhdot = s.hdot;
  double* __restrict bvcx = s.vcx;
  double* __restrict bvcy = s.vcy;
  double* __restrict bvcz = s.vcz;
  double* __restrict bwrx = s.wrx;
  double* __restrict bwry = s.wry;
  double* __restrict bwrz = s.wrz;
  double* __restrict bwmx = s.wmx;
  double* __restrict bwmy = s.wmy;
  double* __restrict bwmz = s.wmz;
  double* __restrict bfe = s.fn_elastic;
  double* __restrict bkn = s.kn;
  double* __restrict bks = s.k_step;
  double* __restrict bfn = s.fn;
  double* __restrict bftx = s.ftx;
  double* __restrict bfty = s.fty;
  double* __restrict bftz = s.ftz;
  double* __restrict bmx = s.mx;
  double* __restrict bmy = s.my;
  double* __restrict bmz = s.mz;
  std::uint64_t* __restrict bflags = s.flags;
#pragma omp simd
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t a = bi[k], b = bj[k];
    const double dx = bnx[k], dy = bny[k], dz = bnz[k];  // branch vector, normalised here
    const double r = std::sqrt(br[k]);                    // from r²
    const double inv = 1.0 / r;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double Ra = bRa[k], Rb = bRb[k];
    const double h = Ra + Rb - r;
    const double la = Ra - 0.5 * h, lb = Rb - 0.5 * h;
    const double dvx = vx[b] - vx[a] + e0 * dx;
    const double dvy = vy[b] - vy[a] + e1 * dy;
    const double dvz = vz[b] - vz[a] + e2 * dz;
    const double wax = wx[a], way = wy[a], waz = wz[a], wbx = wx[b], wby = wy[b], wbz = wz[b];
    // lever-weighted spin la w_a + lb w_b, crossed with n
    const double qx = la * wax + lb * wbx, qy = la * way + lb * wby, qz = la * waz + lb * wbz;
    bnx[k] = nx;
    bny[k] = ny;
    bnz[k] = nz;
    br[k] = r;
    bh[k] = h;
    bRstar[k] = Ra * Rb / (Ra + Rb);
    const double ma = mass[a], mb = mass[b];
    bmstar[k] = ma * mb / (ma + mb);
    binvm[k] = (ma + mb) / (ma * mb);
    bli[k] = la;
    blj[k] = lb;
    brmin[k] = Ra < Rb ? Ra : Rb;
    bdvx[k] = dvx;
    bdvy[k] = dvy;
    bdvz[k] = dvz;
    bhdot[k] = -(dvx * nx + dvy * ny + dvz * nz);
    bvcx[k] = dvx - (qy * nz - qz * ny);
    bvcy[k] = dvy - (qz * nx - qx * nz);
    bvcz[k] = dvz - (qx * ny - qy * nx);
    bwrx[k] = wax - wbx;
    bwry[k] = way - wby;
    bwrz[k] = waz - wbz;
    bwmx[k] = 0.5 * (wax + wbx);
    bwmy[k] = 0.5 * (way + wby);
    bwmz[k] = 0.5 * (waz + wbz);
    bfe[k] = 0.0;
    bkn[k] = 0.0;
    bks[k] = 0.0;
    bfn[k] = 0.0;
    bftx[k] = 0.0;
    bfty[k] = 0.0;
    bftz[k] = 0.0;
    bmx[k] = 0.0;
    bmy[k] = 0.0;
    bmz[k] = 0.0;
    bflags[k] = kInRange | (h > 0.0 ? kTouching : 0);
  }
}

#if WETDEM_AVX512
/// 2 with AVX-512, 8 pairs at a time, the grains' data loaded one by one;
/// the expressions of geometry(), with the vector operators.
WETDEM_PHASE void geometry_avx512(const Kernel& K, ChunkScratch& s, std::size_t n) {
  const double* __restrict mass = K.mass;
  const double* __restrict vx = K.vx;
  const double* __restrict vy = K.vy;
  const double* __restrict vz = K.vz;
  const double* __restrict wx = K.wx;
  const double* __restrict wy = K.wy;
  const double* __restrict wz = K.wz;
  const __m512d e0 = _mm512_set1_pd(K.e0), e1 = _mm512_set1_pd(K.e1), e2 = _mm512_set1_pd(K.e2);
  const __m512d one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5), zero = _mm512_setzero_pd();
  const __m512i inrange = _mm512_set1_epi64(kInRange), inrange_touching = _mm512_set1_epi64(kInRange | kTouching);
  for (std::size_t k = 0; k < n; k += 8) {
    const std::uint32_t* a = s.i + k;
    const std::uint32_t* b = s.j + k;
#define WETDEM_G(arr, ix) \
  _mm512_set_pd(arr[ix[7]], arr[ix[6]], arr[ix[5]], arr[ix[4]], arr[ix[3]], arr[ix[2]], arr[ix[1]], arr[ix[0]])
    const __m512d vxa = WETDEM_G(vx, a), vya = WETDEM_G(vy, a), vza = WETDEM_G(vz, a);
    const __m512d vxb = WETDEM_G(vx, b), vyb = WETDEM_G(vy, b), vzb = WETDEM_G(vz, b);
    const __m512d wax = WETDEM_G(wx, a), way = WETDEM_G(wy, a), waz = WETDEM_G(wz, a);
    const __m512d wbx = WETDEM_G(wx, b), wby = WETDEM_G(wy, b), wbz = WETDEM_G(wz, b);
    const __m512d ma = WETDEM_G(mass, a), mb = WETDEM_G(mass, b);
#undef WETDEM_G
    const __m512d dx = _mm512_load_pd(s.nx + k), dy = _mm512_load_pd(s.ny + k), dz = _mm512_load_pd(s.nz + k);
    const __m512d r = _mm512_sqrt_pd(_mm512_load_pd(s.r + k));
    const __m512d inv = one / r;
    const __m512d nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const __m512d Ra = _mm512_load_pd(s.Ra + k), Rb = _mm512_load_pd(s.Rb + k);
    const __m512d h = Ra + Rb - r;
    const __m512d la = Ra - half * h, lb = Rb - half * h;
    const __m512d dvx = vxb - vxa + e0 * dx;
    const __m512d dvy = vyb - vya + e1 * dy;
    const __m512d dvz = vzb - vza + e2 * dz;
    const __m512d qx = la * wax + lb * wbx, qy = la * way + lb * wby, qz = la * waz + lb * wbz;
    _mm512_store_pd(s.nx + k, nx);
    _mm512_store_pd(s.ny + k, ny);
    _mm512_store_pd(s.nz + k, nz);
    _mm512_store_pd(s.r + k, r);
    _mm512_store_pd(s.h + k, h);
    _mm512_store_pd(s.Rstar + k, Ra * Rb / (Ra + Rb));
    _mm512_store_pd(s.mstar + k, ma * mb / (ma + mb));
    _mm512_store_pd(s.inv_mstar + k, (ma + mb) / (ma * mb));
    _mm512_store_pd(s.li + k, la);
    _mm512_store_pd(s.lj + k, lb);
    _mm512_store_pd(s.rmin + k, _mm512_min_pd(Ra, Rb));  // Ra < Rb ? Ra : Rb
    _mm512_store_pd(s.dvx + k, dvx);
    _mm512_store_pd(s.dvy + k, dvy);
    _mm512_store_pd(s.dvz + k, dvz);
    _mm512_store_pd(s.hdot + k, -(dvx * nx + dvy * ny + dvz * nz));
    _mm512_store_pd(s.vcx + k, dvx - (qy * nz - qz * ny));
    _mm512_store_pd(s.vcy + k, dvy - (qz * nx - qx * nz));
    _mm512_store_pd(s.vcz + k, dvz - (qx * ny - qy * nx));
    _mm512_store_pd(s.wrx + k, wax - wbx);
    _mm512_store_pd(s.wry + k, way - wby);
    _mm512_store_pd(s.wrz + k, waz - wbz);
    _mm512_store_pd(s.wmx + k, half * (wax + wbx));
    _mm512_store_pd(s.wmy + k, half * (way + wby));
    _mm512_store_pd(s.wmz + k, half * (waz + wbz));
    for (double* z : {s.fn_elastic, s.kn, s.k_step, s.fn, s.ftx, s.fty, s.ftz, s.mx, s.my, s.mz}) _mm512_store_pd(z + k, zero);
    const __mmask8 touch = _mm512_cmp_pd_mask(h, zero, _CMP_GT_OQ);
    _mm512_store_si512(s.flags + k, _mm512_mask_blend_epi64(touch, inrange, inrange_touching));
  }
}
#endif

/// 3a. The laws' history columns of the batch, from the store.
WETDEM_PHASE void load_history(const Kernel& K, ChunkScratch& s, std::size_t n) {
  const std::uint32_t* __restrict bpair = s.pair;
  for (std::size_t c = 0; c < K.ncol; ++c) {
    const double* __restrict H = K.hist[c];
    double* __restrict hb = s.hist[c].v;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) hb[k] = H[bpair[k]];
  }
}

/// 3c. ... and back.
WETDEM_PHASE void save_history(const Kernel& K, const ChunkScratch& s, std::size_t n) {
  const std::uint32_t* __restrict bpair = s.pair;
  for (std::size_t c = 0; c < K.ncol; ++c) {
    double* __restrict H = K.hist[c];
    const double* __restrict hb = s.hist[c].v;
    for (std::size_t k = 0; k < n; ++k) H[bpair[k]] = hb[k];
  }
}

/// Statistics of one chunk.
struct ChunkStats {
  std::size_t touching = 0, distant = 0, sliding = 0;
  double kmax = 0.0;
};

/// 4a. Pair forces and torques, branch vectors, overlaps; counts.
WETDEM_PHASE ChunkStats pair_results(ChunkScratch& s, std::size_t n) {
  const double* __restrict bnx = s.nx;
  const double* __restrict bny = s.ny;
  const double* __restrict bnz = s.nz;
  const double* __restrict br = s.r;
  const double* __restrict bh = s.h;
  const double* __restrict bli = s.li;
  const double* __restrict blj = s.lj;
  const double* __restrict brmin = s.rmin;
  const double* __restrict bkn = s.kn;
  const double* __restrict bks = s.k_step;
  const double* __restrict binvm = s.inv_mstar;
  const double* __restrict bfn = s.fn;
  const double* __restrict bftx = s.ftx;
  const double* __restrict bfty = s.fty;
  const double* __restrict bftz = s.ftz;
  const double* __restrict bmx = s.mx;
  const double* __restrict bmy = s.my;
  const double* __restrict bmz = s.mz;
  const std::uint64_t* __restrict bflags = s.flags;
  double* __restrict Fx = s.Fx;
  double* __restrict Fy = s.Fy;
  double* __restrict Fz = s.Fz;
  double* __restrict tix = s.tix;
  double* __restrict tiy = s.tiy;
  double* __restrict tiz = s.tiz;
  double* __restrict tjx = s.tjx;
  double* __restrict tjy = s.tjy;
  double* __restrict tjz = s.tjz;
  double* __restrict bx = s.bx;
  double* __restrict by = s.by;
  double* __restrict bz = s.bz;
  double* __restrict ov = s.ov;
  std::size_t touching = 0, distant = 0, sliding = 0;
  double kmax = 0.0;
#pragma omp simd reduction(+ : touching, distant, sliding) reduction(max : kmax)
  for (std::size_t k = 0; k < n; ++k) {
    const double nx = bnx[k], ny = bny[k], nz = bnz[k];
    const double ftx = bftx[k], fty = bfty[k], ftz = bftz[k];
    const double fn = bfn[k];
    Fx[k] = fn * nx + ftx;
    Fy[k] = fn * ny + fty;
    Fz[k] = fn * nz + ftz;
    // c = n × ft; torque on i: (l_i n) × (−F) = −l_i c; on j: (−l_j n) × F = −l_j c.
    const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
    tix[k] = -bli[k] * cx + bmx[k];
    tiy[k] = -bli[k] * cy + bmy[k];
    tiz[k] = -bli[k] * cz + bmz[k];
    tjx[k] = -blj[k] * cx - bmx[k];
    tjy[k] = -blj[k] * cy - bmy[k];
    tjz[k] = -blj[k] * cz - bmz[k];
    const double r = br[k];
    bx[k] = r * nx;
    by[k] = r * ny;
    bz[k] = r * nz;
    const std::uint64_t f = bflags[k];
    const bool touch = (f & kTouching) != 0;
    touching += touch;
    distant += !touch & ((f & kDistant) != 0);
    sliding += (f & kSliding) != 0;
    const double kt = touch ? bkn[k] : 0.0, ks = bks[k];
    const double km = (ks > kt ? ks : kt) * binvm[k];
    kmax = km > kmax ? km : kmax;
    ov[k] = touch ? bh[k] / brmin[k] : 0.0;
  }
  return {touching, distant, sliding, kmax};
}

/// 4b. Results into the store (by pair), virial and largest overlap, in pair
/// order.
WETDEM_PHASE void store_results(const Kernel& K, const ChunkScratch& s, std::size_t n, Sym3& virial, double& omax,
                                std::uint32_t& opair) {
  double* __restrict Cfx = K.Cfx;
  double* __restrict Cfy = K.Cfy;
  double* __restrict Cfz = K.Cfz;
  double* __restrict Cfn = K.Cfn;
  double* __restrict Ctix = K.Ctix;
  double* __restrict Ctiy = K.Ctiy;
  double* __restrict Ctiz = K.Ctiz;
  double* __restrict Ctjx = K.Ctjx;
  double* __restrict Ctjy = K.Ctjy;
  double* __restrict Ctjz = K.Ctjz;
  std::uint8_t* __restrict state = K.state;
  const std::uint32_t* __restrict bpair = s.pair;
  const double* __restrict Fx = s.Fx;
  const double* __restrict Fy = s.Fy;
  const double* __restrict Fz = s.Fz;
  const double* __restrict tix = s.tix;
  const double* __restrict tiy = s.tiy;
  const double* __restrict tiz = s.tiz;
  const double* __restrict tjx = s.tjx;
  const double* __restrict tjy = s.tjy;
  const double* __restrict tjz = s.tjz;
  const double* __restrict bx = s.bx;
  const double* __restrict by = s.by;
  const double* __restrict bz = s.bz;
  const double* __restrict ov = s.ov;
  const double* __restrict bfn = s.fn;
  const std::uint64_t* __restrict bflags = s.flags;
  double v0 = 0, v1 = 0, v2 = 0, v3 = 0, v4 = 0, v5 = 0, om = 0.0;
  std::uint32_t op = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t p = bpair[k];
    Cfx[p] = Fx[k];
    Cfy[p] = Fy[k];
    Cfz[p] = Fz[k];
    Cfn[p] = bfn[k];
    Ctix[p] = tix[k];
    Ctiy[p] = tiy[k];
    Ctiz[p] = tiz[k];
    Ctjx[p] = tjx[k];
    Ctjy[p] = tjy[k];
    Ctjz[p] = tjz[k];
    state[p] = static_cast<std::uint8_t>(bflags[k]);
    v0 += Fx[k] * bx[k];
    v1 += Fy[k] * by[k];
    v2 += Fz[k] * bz[k];
    v3 += 0.5 * (Fy[k] * bz[k] + Fz[k] * by[k]);  // symmetric part: F ⊗ r is symmetric only at equilibrium
    v4 += 0.5 * (Fx[k] * bz[k] + Fz[k] * bx[k]);
    v5 += 0.5 * (Fx[k] * by[k] + Fy[k] * bx[k]);
    if (ov[k] > om) {
      om = ov[k];
      op = p;
    }
  }
  virial = {v0, v1, v2, v3, v4, v5};
  omax = om;
  opair = op;
}

}  // namespace

struct System::Scratch : ChunkScratch {
  Scratch() {
    ContactBatch& b = batch;
    b.pair = pair; b.i = i; b.j = j;
    b.nx = nx; b.ny = ny; b.nz = nz; b.r = r; b.h = h; b.Rstar = Rstar; b.mstar = mstar; b.inv_mstar = inv_mstar;
    b.dvx = dvx; b.dvy = dvy; b.dvz = dvz; b.hdot = hdot; b.vcx = vcx; b.vcy = vcy; b.vcz = vcz;
    b.wrx = wrx; b.wry = wry; b.wrz = wrz; b.wmx = wmx; b.wmy = wmy; b.wmz = wmz;
    b.fn_elastic = fn_elastic; b.kn = kn; b.k_step = k_step; b.fn = fn; b.ftx = ftx; b.fty = fty; b.ftz = ftz;
    b.mx = mx; b.my = my; b.mz = mz; b.flags = flags;
  }
  /// Sizes the history buffers for the composition (once, not per step).
  void configure(const std::vector<LawSlot>& laws, std::size_t ncol) {
    hist.assign(ncol, HistColumn{});
    law_hist.resize(laws.size());
    for (std::size_t l = 0; l < laws.size(); ++l) {
      law_hist[l].clear();
      for (std::size_t c : laws[l].columns) law_hist[l].push_back(hist[c].v);
    }
  }
};

namespace {

/// One chunk: reach, batch, laws, results (see wetdem/system.hpp).
void evaluate_chunk(const Kernel& K, const std::vector<LawSlot>& laws, ChunkScratch& cs, std::size_t chunk,
                    detail::ChunkResult& out) {
  const std::size_t p0 = chunk * kChunk;
  const std::size_t m = std::min(kChunk, K.npairs - p0);
  std::size_t n;
#if WETDEM_AVX512
  if (K.vector_path) {
    n = reach_compact_avx512(K, cs, p0, m);
  } else
#endif
  {
    reach_test(K, cs, p0, m);
    n = compact(K, cs, p0, m);
  }
  pad_batch(cs, p0, n);
  // The geometry and the history are computed for whole vectors of pairs, up
  // to n16, over the padding that pad_batch() set (never used).
  const std::size_t n16 = std::min((n + 15) & ~std::size_t(15), kChunk);
#if WETDEM_AVX512
  if (K.vector_path)
    geometry_avx512(K, cs, n16);
  else
#endif
    geometry(K, cs, n16);
  if (n > 0 && !laws.empty()) {
    load_history(K, cs, n16);
    cs.batch.n = n;
    cs.batch.dt = K.dt;
    for (std::size_t l = 0; l < laws.size(); ++l) {
      cs.batch.hist = cs.law_hist[l].data();
      laws[l].law->compute(cs.batch);
    }
    save_history(K, cs, n);
  }
  const ChunkStats st = pair_results(cs, n);
  store_results(K, cs, n, out.virial, out.omax, out.opair);
  out.counts = {st.touching, st.distant, st.sliding, n};
  out.kmax = st.kmax;
}

}  // namespace

System::System() = default;

bool System::vector_path_compiled() {
#if WETDEM_AVX512
  return true;
#else
  return false;
#endif
}
System::~System() = default;

void check_composition(const std::vector<LawSlot>& laws) {
  static const char* role_names[] = {"normal", "tangential", "rolling"};
  static const unsigned role_bits[] = {kRoleNormal, kRoleTangential, kRoleRolling};
  static const char* quantity_names[] = {"the elastic normal force fn_elastic", "the normal stiffness kn"};
  unsigned provided = 0;
  std::vector<std::string> owner(3);
  for (std::size_t k = 0; k < laws.size(); ++k) {
    const auto& s = laws[k];
    if (!s.law) throw std::invalid_argument("contact law '" + s.name + "' was not created");
    for (int r = 0; r < 3; ++r) {
      if (!(s.law->roles() & role_bits[r])) continue;
      if (!owner[r].empty())
        throw std::invalid_argument("contact laws '" + owner[r] + "' and '" + s.name + "' both provide the " +
                                    role_names[r] + " force: a composition takes one " + role_names[r] + " law");
      owner[r] = s.name;
    }
    const unsigned missing = s.law->needs() & ~provided;
    for (int q = 0; q < 2; ++q) {
      if (!(missing & (1u << q))) continue;
      throw std::invalid_argument("contact law '" + s.name + "' needs " + quantity_names[q] +
                                  ", which no law before it provides: put a normal law (e.g. hertz or "
                                  "linear) before '" + s.name + "' in /contact_laws");
    }
    provided |= s.law->provides();
  }
  if (!laws.empty() && owner[0].empty()) {
    std::string list;
    for (const auto& s : laws) list += (list.empty() ? "" : ", ") + s.name;
    if (laws.size() > 0 && (owner[1].size() || owner[2].size()))
      throw std::invalid_argument("the composition [" + list + "] has a tangential or rolling law but no normal law");
  }
}

void System::set_laws(std::vector<LawSlot> laws) {
  check_composition(laws);
  contacts = ContactStore{};
  column_odd_.clear();
  ++laws_generation_;
  std::vector<std::string> seen;
  for (auto& s : laws) {
    std::string prefix = s.name;
    int dup = 1;
    while (std::find(seen.begin(), seen.end(), prefix) != seen.end()) prefix = s.name + "@" + std::to_string(++dup);
    seen.push_back(prefix);
    s.columns.clear();
    for (const auto& col : s.law->history()) {
      s.columns.push_back(contacts.add_column(prefix + "." + col.name));
      column_odd_.push_back(col.odd);
    }
  }
  laws_ = std::move(laws);
  neighbours.range = list_range();
  neighbours.valid = false;
}

double System::list_range() const {
  // The automatic time step evaluates pairs up to skin/4 apart when they
  // close fast (closing_band()): the list must hold them all.
  const double r = interaction_range();
  return time_step.dt > 0.0 ? r : std::max(r, 0.25 * neighbours.skin);
}

double System::interaction_range() const {
  double r = 0.0;
  for (const auto& s : laws_) r = std::max(r, s.law->range());
  return r;
}

void System::set_skin(double skin) {
  neighbours.skin = skin;
  neighbours.valid = false;
}

void System::gather_forces() {
  // For grain g this adds, in increasing pair index, first the pairs where g
  // is j, then those where g is i: the order of the pairs in the store (sorted
  // by (i, j), so every pair (x, g) comes before every pair (g, y)), for any
  // number of threads.  Pairs out of reach hold exact zeros and are added
  // too: from +0, a sum of doubles never becomes −0, so adding +0 changes no
  // bit, and the loop needs no branch.  An orphaned worksharing loop: run by
  // the team of compute_forces (or serially outside a parallel region).
  Particles& P = particles;
  const ContactStore& C = contacts;
  const std::uint32_t* __restrict jstart = by_j_start_.data();
  const std::uint32_t* __restrict jpair = by_j_pair_.data();
  const std::uint32_t* __restrict istart = by_i_start_.data();
  const double* __restrict Cfx = C.fx.data();
  const double* __restrict Cfy = C.fy.data();
  const double* __restrict Cfz = C.fz.data();
  const double* __restrict Ctix = C.tix.data();
  const double* __restrict Ctiy = C.tiy.data();
  const double* __restrict Ctiz = C.tiz.data();
  const double* __restrict Ctjx = C.tjx.data();
  const double* __restrict Ctjy = C.tjy.data();
  const double* __restrict Ctjz = C.tjz.data();
  double* __restrict Pfx = P.fx.data();
  double* __restrict Pfy = P.fy.data();
  double* __restrict Pfz = P.fz.data();
  double* __restrict Ptx = P.tx.data();
  double* __restrict Pty = P.ty.data();
  double* __restrict Ptz = P.tz.data();
  const long n = static_cast<long>(P.size());
#pragma omp for schedule(static)
  for (long g = 0; g < n; ++g) {
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
    for (std::uint32_t q = jstart[g]; q < jstart[g + 1]; ++q) {
      const std::uint32_t p = jpair[q];
      fx += Cfx[p];
      fy += Cfy[p];
      fz += Cfz[p];
      tx += Ctjx[p];
      ty += Ctjy[p];
      tz += Ctjz[p];
    }
    for (std::uint32_t p = istart[g]; p < istart[g + 1]; ++p) {
      fx -= Cfx[p];
      fy -= Cfy[p];
      fz -= Cfz[p];
      tx += Ctix[p];
      ty += Ctiy[p];
      tz += Ctiz[p];
    }
    Pfx[g] = fx;
    Pfy[g] = fy;
    Pfz[g] = fz;
    Ptx[g] = tx;
    Pty[g] = ty;
    Ptz[g] = tz;
  }
}

void System::spatial_sort() {
  Particles& P = particles;
  const std::size_t n = P.size();
  if (n < 2) return;
  double rmax = 0.0;
  for (double r : P.radius) rmax = std::max(rmax, r);
  const double rc = 2.0 * rmax + neighbours.range + neighbours.skin;
  int nb[3];
  for (int a = 0; a < 3; ++a) nb[a] = std::max(1, static_cast<int>(std::floor(cell.L[a] / rc)));
  auto bin = [&](double s, int a) {
    const double w = s - std::floor(s);
    return std::min(nb[a] - 1, std::max(0, static_cast<int>(w * nb[a])));
  };
  const std::size_t nbins = std::size_t(nb[0]) * nb[1] * nb[2];
  std::vector<std::uint32_t> key(n), start(nbins + 1, 0), order(n), new_index(n);
  for (std::size_t k = 0; k < n; ++k) {
    key[k] = static_cast<std::uint32_t>((std::size_t(bin(P.sx[k], 0)) * nb[1] + bin(P.sy[k], 1)) * nb[2] +
                                        bin(P.sz[k], 2));
    ++start[key[k] + 1];
  }
  for (std::size_t b = 0; b < nbins; ++b) start[b + 1] += start[b];
  for (std::size_t k = 0; k < n; ++k) order[start[key[k]]++] = static_cast<std::uint32_t>(k);  // stable
  for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
  P.permute(order);
  contacts.renumber(new_index, column_odd_);
  neighbours.valid = false;
  last_sort = neighbours.rebuilds();
}

double System::closing_speed_bound() const {
  const Particles& P = particles;
  const std::size_t n = P.size();
  double v2 = 0.0, rmax = 0.0;
#pragma omp simd reduction(max : v2, rmax)
  for (std::size_t k = 0; k < n; ++k) {
    const double w = P.vx[k] * P.vx[k] + P.vy[k] * P.vy[k] + P.vz[k] * P.vz[k];
    v2 = w > v2 ? w : v2;
    rmax = P.radius[k] > rmax ? P.radius[k] : rmax;
  }
  const double emax = std::max({std::abs(cell.rate(0)), std::abs(cell.rate(1)), std::abs(cell.rate(2))});
  return 2.0 * std::sqrt(v2) + emax * (2.0 * rmax + neighbours.range + neighbours.skin);
}

void System::update_time_step() {
  if (time_step.dt > 0.0) {
    dt = time_step.dt;
    return;
  }
  double d = time_step.dt_max;
  if (max_k_over_m_ > 0.0) d = std::min(d, time_step.fraction / std::sqrt(max_k_over_m_));
  // A pair closes by at most half the gap within which pairs are evaluated
  // (compute_forces: the laws' range, or the closing band up to skin/4 —
  // the range the list covers).
  // The closing speed is taken from the current state (the same after a resume).
  const double seen = list_range();
  const double u = closing_speed_bound();
  if (u > 0.0 && seen > 0.0) d = std::min(d, seen / (2.0 * TimeStepPolicy::kDtGrowth * u));
  if (dt > 0.0) d = std::min(d, TimeStepPolicy::kDtGrowth * dt);
  dt = d;
}

double System::closing_band() const {
  if (time_step.dt > 0.0) return 0.0;  // fixed dt: the recipe's responsibility
  const double cap = 0.25 * neighbours.skin;
  if (interaction_range() >= cap) return 0.0;  // the laws' range already covers it
  // Pairs that may touch within the next step (dt grows by kDtGrowth at most),
  // with a factor 2 of margin; the closing speed of the state being evaluated.
  return std::min(cap, 2.0 * TimeStepPolicy::kDtGrowth * closing_speed_bound() * dt);
}

void System::restore_results(const Sym3& virial, const InteractionCounts& counts, double max_k_over_m) {
  virial_ = virial;
  counts_ = counts;
  max_k_over_m_ = max_k_over_m;
  forces_valid = true;
}

void System::rebuild_pair_indices() {
  // CSR indices of the pairs by i (contiguous) and by j (transposed), for the gather.
  const std::size_t n = particles.size(), m = contacts.size();
    by_i_start_.assign(n + 1, 0);
    by_j_start_.assign(n + 1, 0);
    for (std::size_t p = 0; p < m; ++p) {
      ++by_i_start_[contacts.i[p] + 1];
      ++by_j_start_[contacts.j[p] + 1];
    }
    for (std::size_t g = 0; g < n; ++g) {
      by_i_start_[g + 1] += by_i_start_[g];
      by_j_start_[g + 1] += by_j_start_[g];
    }
    by_j_pair_.resize(m);
    std::vector<std::uint32_t> fill(by_j_start_.begin(), by_j_start_.end() - 1);
    for (std::size_t p = 0; p < m; ++p) by_j_pair_[fill[contacts.j[p]]++] = static_cast<std::uint32_t>(p);
}

void System::compute_forces() {
  if (neighbours.range != list_range()) neighbours.valid = false;  // policy or skin changed
  if (neighbours.needs_rebuild(particles, cell)) {
    check_finite_positions(particles);  // before the sort bins them
    if (sort_interval > 0 && neighbours.rebuilds() - last_sort >= sort_interval) spatial_sort();
    neighbours.range = list_range();
    neighbours.rebuild(particles, cell, contacts);
    rebuild_pair_indices();
  }
  if (by_i_start_.size() != particles.size() + 1 || by_j_pair_.size() != contacts.size()) rebuild_pair_indices();
  // Pointers to the store's history columns (the store may have reallocated).
  const std::size_t ncol = contacts.history.size();
  hist_cols_.resize(ncol);
  for (std::size_t c = 0; c < ncol; ++c) hist_cols_[c] = contacts.history[c].data();
  const std::size_t nchunks = (contacts.size() + kChunk - 1) / kChunk;
  chunks_.resize(nchunks);
  const int nt = std::max(1, threads);
  if (scratch_config_ != laws_generation_) {  // a new composition: history buffers resized
    scratch_.clear();
    scratch_config_ = laws_generation_;
  }
  while (scratch_.size() < static_cast<std::size_t>(nt)) {
    scratch_.push_back(std::make_unique<Scratch>());
    scratch_.back()->configure(laws_, ncol);
  }

  Particles& P = particles;
  ContactStore& C = contacts;
  const Kernel K{P.sx.data(), P.sy.data(), P.sz.data(), P.radius.data(), P.mass.data(),
                 P.vx.data(), P.vy.data(), P.vz.data(), P.wx.data(), P.wy.data(), P.wz.data(),
                 C.i.data(), C.j.data(), C.shx.data(), C.shy.data(), C.shz.data(), C.state.data(),
                 hist_cols_.data(), ncol, C.size(),
                 C.fx.data(), C.fy.data(), C.fz.data(), C.fn.data(), C.tix.data(), C.tiy.data(), C.tiz.data(),
                 C.tjx.data(), C.tjy.data(), C.tjz.data(),
                 cell.L[0], cell.L[1], cell.L[2], cell.rate(0), cell.rate(1), cell.rate(2),
                 std::max(interaction_range(), closing_band()), dt,
                 vector_path && vector_path_compiled()};
  const long nc = static_cast<long>(nchunks);
  // One team for the whole evaluation: chunks (static schedule, fixed
  // boundaries), then the per-grain gather after the implicit barrier.
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
#ifdef _OPENMP
    Scratch& s = *scratch_[omp_get_thread_num()];
#else
    Scratch& s = *scratch_[0];
#endif
#pragma omp for schedule(static)
    for (long c = 0; c < nc; ++c) evaluate_chunk(K, laws_, s, static_cast<std::size_t>(c), chunks_[c]);
    gather_forces();
  }

  // Chunk results, combined in chunk order.
  virial_ = Sym3{};
  counts_ = InteractionCounts{};
  max_k_over_m_ = 0.0;
  double omax = 0.0;
  std::uint32_t opair = 0;
  for (const detail::ChunkResult& r : chunks_) {
    for (int k = 0; k < 6; ++k) virial_[k] += r.virial[k];
    counts_.touching += r.counts.touching;
    counts_.distant += r.counts.distant;
    counts_.sliding += r.counts.sliding;
    counts_.in_range += r.counts.in_range;
    max_k_over_m_ = std::max(max_k_over_m_, r.kmax);
    if (r.omax > omax) {
      omax = r.omax;
      opair = r.opair;
    }
  }
  const bool finite = std::isfinite(virial_[0] + virial_[1] + virial_[2] + virial_[3] + virial_[4] + virial_[5]);
  if (!finite || omax > max_overlap_fraction) {
    std::ostringstream m;
    m << "simulation blew up at step " << step << " (t = " << time << " s): ";
    if (!finite)
      m << "non-finite forces";
    else
      m << "grains " << particles.id[contacts.i[opair]] << " and " << particles.id[contacts.j[opair]]
        << " overlap by " << 100.0 * omax << "% of the smaller radius (limit " << 100.0 * max_overlap_fraction
        << "%)";
    const double tcrit = max_k_over_m_ > 0 ? 1.0 / std::sqrt(max_k_over_m_) : 0.0;
    m << ". Likely cause: the time step dt = " << dt << " s is too large for the stiffest contact";
    if (tcrit > 0) m << " (sqrt(m*/k_N) = " << tcrit << " s, dt should be well below it)";
    m << ", or an initial configuration with large overlaps.";
    throw SimulationError(m.str());
  }
  forces_valid = true;
}

Sym3 System::kinetic_tensor() const {
  const Particles& P = particles;
  Sym3 k{};
  for (std::size_t g = 0; g < P.size(); ++g) {
    const double m = P.mass[g];
    k[0] += m * P.vx[g] * P.vx[g];
    k[1] += m * P.vy[g] * P.vy[g];
    k[2] += m * P.vz[g] * P.vz[g];
    k[3] += m * P.vy[g] * P.vz[g];
    k[4] += m * P.vx[g] * P.vz[g];
    k[5] += m * P.vx[g] * P.vy[g];
  }
  return k;
}

Sym3 System::stress() const {
  const Sym3 k = kinetic_tensor();
  const double inv = 1.0 / cell.volume();
  Sym3 s;
  for (int c = 0; c < 6; ++c) s[c] = (k[c] + virial_[c]) * inv;
  return s;
}

double System::kinetic_energy() const {
  const Particles& P = particles;
  double e = 0.0;
  for (std::size_t g = 0; g < P.size(); ++g)
    e += 0.5 * P.mass[g] * (P.vx[g] * P.vx[g] + P.vy[g] * P.vy[g] + P.vz[g] * P.vz[g]) +
         0.5 * P.inertia[g] * (P.wx[g] * P.wx[g] + P.wy[g] * P.wy[g] + P.wz[g] * P.wz[g]);
  return e;
}

double System::max_force() const {
  const Particles& P = particles;
  double f2 = 0.0;
  for (std::size_t g = 0; g < P.size(); ++g)
    f2 = std::max(f2, P.fx[g] * P.fx[g] + P.fy[g] * P.fy[g] + P.fz[g] * P.fz[g]);
  return std::sqrt(f2);
}

double System::max_torque() const {
  const Particles& P = particles;
  double t2 = 0.0;
  for (std::size_t g = 0; g < P.size(); ++g)
    t2 = std::max(t2, P.tx[g] * P.tx[g] + P.ty[g] * P.ty[g] + P.tz[g] * P.tz[g]);
  return std::sqrt(t2);
}

double System::total_mass() const {
  double m = 0.0;
  for (double x : particles.mass) m += x;
  return m;
}

double System::solid_fraction() const {
  double v = 0.0;
  for (double r : particles.radius) v += 4.0 / 3.0 * M_PI * r * r * r;
  return v / cell.volume();
}

std::array<double, 3> System::position(std::size_t k) const {
  const double s[3] = {particles.sx[k], particles.sy[k], particles.sz[k]};
  std::array<double, 3> x;
  for (int a = 0; a < 3; ++a) {
    double w = s[a] - std::floor(s[a]);
    if (w >= 1.0) w = 0.0;
    x[a] = w * cell.L[a];
  }
  return x;
}

std::vector<int> System::coordination() const {
  std::vector<int> z(particles.size(), 0);
  const ContactStore& C = contacts;
  for (std::size_t p = 0; p < C.size(); ++p) {
    const std::uint8_t f = C.state[p];
    if ((f & kInRange) && (f & (kTouching | kDistant))) {
      ++z[C.i[p]];
      ++z[C.j[p]];
    }
  }
  return z;
}

}  // namespace wetdem
