// The pair pipeline: reach test, batch, laws, pair results (pair_pipeline.hpp).
#include "pair_pipeline.hpp"

#include <algorithm>
#include <cmath>

// The AVX-512 phases mirror portable ones on purpose: they are mostly data
// movement (8 x 4 transposes of the packed grains, compress/expand with the
// reach mask) that GCC does not make from the portable loops, and a portable
// SIMD library (Highway, xsimd) would mean rewriting them without a measured
// gain.  Both paths must give the same bits
// (Determinism.VectorAndPortableForcePathsGiveTheSameBits).
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512DQ__) && defined(__AVX512BW__)
#include <immintrin.h>
#define WETDEM_AVX512 1
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
// GCC 12 warns about _mm512_undefined_pd() inside its own intrinsics (PR 105593).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#endif

namespace wetdem::pipeline {

// Each phase of the force loop is a function of its own (kept out of line, so
// that a profile shows where the time goes and the compiler keeps each loop
// small).
#if defined(__GNUC__)
#define WETDEM_PHASE __attribute__((noinline))
#else
#define WETDEM_PHASE
#endif

namespace {

#if WETDEM_AVX512
/// The packed positions (Kernel::pos: sx, sy, sz, R) of grains ix[0..7], as
/// four vectors: a load of each grain's 32 bytes and a 8 x 4 transpose.
inline void load_pos8(const double* pos, const std::uint32_t* ix, __m512d& x, __m512d& y, __m512d& z, __m512d& R) {
  auto row2 = [&](int l) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(pos + 4 * std::size_t(ix[l]))),
                              _mm256_load_pd(pos + 4 * std::size_t(ix[l + 1])), 1);
  };
  const __m512d z01 = row2(0), z23 = row2(2), z45 = row2(4), z67 = row2(6);
  const __m512d t0 = _mm512_unpacklo_pd(z01, z23), t1 = _mm512_unpackhi_pd(z01, z23);
  const __m512d t2 = _mm512_unpacklo_pd(z45, z67), t3 = _mm512_unpackhi_pd(z45, z67);
  const __m512i lo = _mm512_setr_epi64(0, 4, 1, 5, 8, 12, 9, 13), hi = _mm512_setr_epi64(2, 6, 3, 7, 10, 14, 11, 15);
  x = _mm512_permutex2var_pd(t0, lo, t2);
  z = _mm512_permutex2var_pd(t0, hi, t2);
  y = _mm512_permutex2var_pd(t1, lo, t3);
  R = _mm512_permutex2var_pd(t1, hi, t3);
}

/// The packed kinematics (Kernel::kin: vx, vy, vz, wx, wy, wz, m, 0) of
/// grains ix[0..7], as eight vectors c[0..7]: a load of each grain's 64 bytes
/// and a 8 x 8 transpose.
inline void load_kin8(const double* kin, const std::uint32_t* ix, __m512d c[8]) {
  __m512d r[8];
  for (int l = 0; l < 8; ++l) r[l] = _mm512_load_pd(kin + 8 * std::size_t(ix[l]));
  __m512d t[8], u[8];
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = _mm512_unpacklo_pd(r[2 * k], r[2 * k + 1]);
    t[2 * k + 1] = _mm512_unpackhi_pd(r[2 * k], r[2 * k + 1]);
  }
  // u0 = [a00 a10 a04 a14 a20 a30 a24 a34], u1 = [a02 a12 a06 a16 a22 ...], ...
  u[0] = _mm512_shuffle_f64x2(t[0], t[2], 0x88);
  u[1] = _mm512_shuffle_f64x2(t[0], t[2], 0xDD);
  u[2] = _mm512_shuffle_f64x2(t[1], t[3], 0x88);
  u[3] = _mm512_shuffle_f64x2(t[1], t[3], 0xDD);
  u[4] = _mm512_shuffle_f64x2(t[4], t[6], 0x88);
  u[5] = _mm512_shuffle_f64x2(t[4], t[6], 0xDD);
  u[6] = _mm512_shuffle_f64x2(t[5], t[7], 0x88);
  u[7] = _mm512_shuffle_f64x2(t[5], t[7], 0xDD);
  c[0] = _mm512_shuffle_f64x2(u[0], u[4], 0x88);
  c[4] = _mm512_shuffle_f64x2(u[0], u[4], 0xDD);
  c[2] = _mm512_shuffle_f64x2(u[1], u[5], 0x88);
  c[6] = _mm512_shuffle_f64x2(u[1], u[5], 0xDD);
  c[1] = _mm512_shuffle_f64x2(u[2], u[6], 0x88);
  c[5] = _mm512_shuffle_f64x2(u[2], u[6], 0xDD);
  c[3] = _mm512_shuffle_f64x2(u[3], u[7], 0x88);
  c[7] = _mm512_shuffle_f64x2(u[3], u[7], 0xDD);
}
#endif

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

/// Energy budget: the second half of the work of each law's last force and
/// torques on pair p over this step, which leaves the reach (the first half
/// was accounted by the step that made them, law_energy).
void drop_energy(const Kernel& K, const ChunkScratch& s, std::size_t p) {
  detail::EnergyChunk& e = *s.e_out;
  const std::uint32_t a = K.ci[p], b = K.cj[p];
  const double d[3] = {K.L0 * (K.sx[b] + K.shx[p] - K.sx[a]), K.L1 * (K.sy[b] + K.shy[p] - K.sy[a]),
                       K.L2 * (K.sz[b] + K.shz[p] - K.sz[a])};
  const double dv[3] = {K.vx[b] - K.vx[a] + K.e0 * d[0], K.vy[b] - K.vy[a] + K.e1 * d[1],
                        K.vz[b] - K.vz[a] + K.e2 * d[2]};
  const double wm[3] = {0.5 * (K.wx[a] + K.wx[b]), 0.5 * (K.wy[a] + K.wy[b]), 0.5 * (K.wz[a] + K.wz[b])};
  const double wr[3] = {K.wx[a] - K.wx[b], K.wy[a] - K.wy[b], K.wz[a] - K.wz[b]};
  for (std::size_t l = 0; 2 * l < e.W.size(); ++l) {
    const std::size_t c = K.energy_col + kEnergyColumns * l;
    double wn = 0.0, wt = 0.0;
    for (int q = 0; q < 3; ++q) {
      wn += K.hist[c + q][p] * dv[q];
      wt += K.hist[c + 3 + q][p] * dv[q] + K.hist[c + 6 + q][p] * wm[q] + 0.5 * K.hist[c + 9 + q][p] * wr[q];
    }
    e.W[2 * l] += 0.5 * K.dt * wn;
    e.W[2 * l + 1] += 0.5 * K.dt * wt;
  }
}

/// A pair that has left the reach of every law loses its history and results.
void drop_pair(const Kernel& K, const ChunkScratch& s, std::size_t p) {
  if (K.energy_col != kNoEnergy && K.energy_step) drop_energy(K, s, p);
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
    if ((s.qin[q] ^ 1u) & state[q] & kInRange) drop_pair(K, s, p0 + q);
  }
  return n;
}

#if WETDEM_AVX512
/// 1a + 1b with AVX-512, 8 pairs at a time: the grains' positions and radii
/// from the packed copy (one load per grain and a transpose, load_pos8), the
/// reach test, and each batch array compressed in a register and stored
/// whole (the spare entries take the overhang).  Same arithmetic as
/// reach_test().
WETDEM_PHASE std::size_t reach_compact_avx512(const Kernel& K, ChunkScratch& s, std::size_t p0, std::size_t m) {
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
    __m512d sxa, sya, sza, Ra, sxb, syb, szb, Rb;
    load_pos8(K.pos, a, sxa, sya, sza, Ra);
    load_pos8(K.pos, b, sxb, syb, szb, Rb);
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
    s.kmask[q / 8] = k;
    // left the reach: dropped (rare)
    const __mmask8 was = _mm512_mask_test_epi64_mask(
        valid, _mm512_maskz_cvtepu8_epi64(valid, _mm_maskz_loadu_epi8(valid, state + q)), _mm512_set1_epi64(kInRange));
    if (__mmask8 drop = was & static_cast<__mmask8>(~k))
      for (unsigned l = 0; l < 8; ++l)
        if (drop & (1u << l)) drop_pair(K, s, p0 + q + l);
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
/// 2 with AVX-512, 8 pairs at a time, the grains' kinematics from the packed
/// copy (load_kin8); the expressions of geometry(), with the vector operators.
WETDEM_PHASE void geometry_avx512(const Kernel& K, ChunkScratch& s, std::size_t n) {
  const __m512d e0 = _mm512_set1_pd(K.e0), e1 = _mm512_set1_pd(K.e1), e2 = _mm512_set1_pd(K.e2);
  const __m512d one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5), zero = _mm512_setzero_pd();
  const __m512i inrange = _mm512_set1_epi64(kInRange), inrange_touching = _mm512_set1_epi64(kInRange | kTouching);
  for (std::size_t k = 0; k < n; k += 8) {
    const std::uint32_t* a = s.i + k;
    const std::uint32_t* b = s.j + k;
    __m512d ka[8], kb[8];
    load_kin8(K.kin, a, ka);
    load_kin8(K.kin, b, kb);
    const __m512d vxa = ka[0], vya = ka[1], vza = ka[2], wax = ka[3], way = ka[4], waz = ka[5], ma = ka[6];
    const __m512d vxb = kb[0], vyb = kb[1], vzb = kb[2], wbx = kb[3], wby = kb[4], wbz = kb[5], mb = kb[6];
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

#if WETDEM_AVX512
// The vector path of 3a, 3c and 4b: the chunk's pairs are contiguous in the
// store, so each 8 of them are one vector, compressed into the batch (or
// expanded from it) with the reach mask of reach_compact_avx512() — in place
// of one indexed load or store per pair.  Pure data movement: the same values.

/// 3a, vector path; the padding up to n16 is zeroed.
WETDEM_PHASE void load_history_avx512(const Kernel& K, ChunkScratch& s, std::size_t p0, std::size_t m,
                                      std::size_t n16) {
  for (std::size_t c = 0; c < K.ncol; ++c) {
    const double* H = K.hist[c] + p0;
    double* hb = s.hist[c].v;
    std::size_t o = 0;
    for (std::size_t q = 0; q < m; q += 8) {
      const __mmask8 k = s.kmask[q / 8];
      _mm512_storeu_pd(hb + o, _mm512_maskz_compress_pd(k, _mm512_maskz_loadu_pd(k, H + q)));
      o += static_cast<std::size_t>(__builtin_popcount(k));
    }
    for (std::size_t k = o; k < n16; ++k) hb[k] = 0.0;
  }
}

/// 3c, vector path.
WETDEM_PHASE void save_history_avx512(const Kernel& K, const ChunkScratch& s, std::size_t p0, std::size_t m) {
  for (std::size_t c = 0; c < K.ncol; ++c) {
    double* H = K.hist[c] + p0;
    const double* hb = s.hist[c].v;
    std::size_t o = 0;
    for (std::size_t q = 0; q < m; q += 8) {
      const __mmask8 k = s.kmask[q / 8];
      _mm512_mask_storeu_pd(H + q, k, _mm512_maskz_expand_pd(k, _mm512_loadu_pd(hb + o)));
      o += static_cast<std::size_t>(__builtin_popcount(k));
    }
  }
}

/// The lanes of the chunk's pairs q .. q+7 that exist.
inline __mmask8 valid_lanes(std::size_t q, std::size_t m) {
  const std::size_t left = m - q;
  return static_cast<__mmask8>(left >= 8 ? 0xffu : (1u << left) - 1u);
}

/// 4b, vector path: the flags into the store.
WETDEM_PHASE void store_state_avx512(const Kernel& K, const ChunkScratch& s, std::size_t p0, std::size_t m) {
  std::uint8_t* state = K.state + p0;
  std::size_t o = 0;
  for (std::size_t q = 0; q < m; q += 8) {
    const __mmask8 k = s.kmask[q / 8];
    if (k) {
      const __m512i f = _mm512_maskz_expand_epi64(k, _mm512_loadu_si512(s.flags + o));
      _mm_mask_storeu_epi8(state + q, k, _mm512_cvtepi64_epi8(f));
    }
    o += static_cast<std::size_t>(__builtin_popcount(k));
  }
}

/// 4c, vector path: the pair forces and torques into the store, 8 pairs of
/// the chunk at a time, of the pairs that name a grain whose first pair is
/// before `before` (all: kStoreAll); the pairs out of reach get zeros.
WETDEM_PHASE void store_forces_avx512(const Kernel& K, const ChunkScratch& s, std::size_t p0, std::size_t m,
                                      std::uint32_t before) {
  double* const dst[10] = {K.Cfx + p0, K.Cfy + p0, K.Cfz + p0, K.Cfn + p0, K.Ctix + p0,
                           K.Ctiy + p0, K.Ctiz + p0, K.Ctjx + p0, K.Ctjy + p0, K.Ctjz + p0};
  const double* const src[10] = {s.Fx, s.Fy, s.Fz, s.fn, s.tix, s.tiy, s.tiz, s.tjx, s.tjy, s.tjz};
  const std::uint32_t* ci = K.ci + p0;
  const std::uint32_t* cj = K.cj + p0;
  std::size_t o = 0;
  for (std::size_t q = 0; q < m; q += 8) {
    const __mmask8 k = s.kmask[q / 8];
    __mmask8 v = valid_lanes(q, m);
    if (before != kStoreAll) {  // the pairs that name a grain whose first pair is before `before`
      const __m256i b = _mm256_set1_epi32(static_cast<int>(before)), zero = _mm256_setzero_si256();
      const __m256i fi = _mm256_mmask_i32gather_epi32(zero, v, _mm256_maskz_loadu_epi32(v, ci + q),
                                                      reinterpret_cast<const int*>(K.first_pair), 4);
      const __m256i fj = _mm256_mmask_i32gather_epi32(zero, v, _mm256_maskz_loadu_epi32(v, cj + q),
                                                      reinterpret_cast<const int*>(K.first_pair), 4);
      v = _mm256_mask_cmplt_epu32_mask(v, fi, b) | _mm256_mask_cmplt_epu32_mask(v, fj, b);
    }
    if (v)
      for (int a = 0; a < 10; ++a)
        _mm512_mask_storeu_pd(dst[a] + q, v, _mm512_maskz_expand_pd(k, _mm512_loadu_pd(src[a] + o)));
    o += static_cast<std::size_t>(__builtin_popcount(k));
  }
}
#endif

/// 4b. The flags into the store.
WETDEM_PHASE void store_state(const Kernel& K, const ChunkScratch& s, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) K.state[s.pair[k]] = static_cast<std::uint8_t>(s.flags[k]);
}

/// 4c. The pair forces and torques into the store (all the chunk's pairs:
/// the portable path does not select); the pairs out of reach get zeros.
WETDEM_PHASE void store_forces(const Kernel& K, const ChunkScratch& s, std::size_t p0, std::size_t m, std::size_t n) {
  double* const dst[10] = {K.Cfx, K.Cfy, K.Cfz, K.Cfn, K.Ctix, K.Ctiy, K.Ctiz, K.Ctjx, K.Ctjy, K.Ctjz};
  const double* const src[10] = {s.Fx, s.Fy, s.Fz, s.fn, s.tix, s.tiy, s.tiz, s.tjx, s.tjy, s.tjz};
  for (int a = 0; a < 10; ++a) {
    double* __restrict d = dst[a];
    const double* __restrict v = src[a];
    std::fill(d + p0, d + p0 + m, 0.0);
    for (std::size_t k = 0; k < n; ++k) d[s.pair[k]] = v[k];
  }
}

/// 4d. The virial, the largest overlap and the grains' sums, in pair order.
/// Sums: force on j +F, on i −F; torques t_j, t_i.  The batch is sorted by
/// i, so grain i's sum is carried in registers along its run of pairs (j > i
/// never names the grain being carried).  One loop: the virial's chain of
/// additions and the grains' loads and stores overlap.
WETDEM_PHASE void virial_and_sums(const GrainSums& G, const ChunkScratch& s, std::size_t n, Sym3& virial,
                                  double& omax, std::uint32_t& opair) {
  const std::uint32_t* __restrict bpair = s.pair;
  const std::uint32_t* __restrict bi = s.i;
  const std::uint32_t* __restrict bj = s.j;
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
  double* __restrict Pfx = G.fx;
  double* __restrict Pfy = G.fy;
  double* __restrict Pfz = G.fz;
  double* __restrict Ptx = G.tx;
  double* __restrict Pty = G.ty;
  double* __restrict Ptz = G.tz;
  double v0 = 0, v1 = 0, v2 = 0, v3 = 0, v4 = 0, v5 = 0, om = 0.0;
  std::uint32_t op = 0;
  std::uint32_t a = n > 0 ? bi[0] : 0;
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
  if (n > 0) fx = Pfx[a], fy = Pfy[a], fz = Pfz[a], tx = Ptx[a], ty = Pty[a], tz = Ptz[a];
  for (std::size_t k = 0; k < n; ++k) {
    const double Fxk = Fx[k], Fyk = Fy[k], Fzk = Fz[k];
    v0 += Fxk * bx[k];
    v1 += Fyk * by[k];
    v2 += Fzk * bz[k];
    v3 += 0.5 * (Fyk * bz[k] + Fzk * by[k]);  // symmetric part: F ⊗ r is symmetric only at equilibrium
    v4 += 0.5 * (Fxk * bz[k] + Fzk * bx[k]);
    v5 += 0.5 * (Fxk * by[k] + Fyk * bx[k]);
    if (ov[k] > om) {
      om = ov[k];
      op = bpair[k];
    }
    const std::uint32_t ak = bi[k], b = bj[k];
    if (ak != a) {
      Pfx[a] = fx; Pfy[a] = fy; Pfz[a] = fz; Ptx[a] = tx; Pty[a] = ty; Ptz[a] = tz;
      a = ak;
      fx = Pfx[a]; fy = Pfy[a]; fz = Pfz[a]; tx = Ptx[a]; ty = Pty[a]; tz = Ptz[a];
    }
    Pfx[b] += Fxk;
    Pfy[b] += Fyk;
    Pfz[b] += Fzk;
    Ptx[b] += tjx[k];
    Pty[b] += tjy[k];
    Ptz[b] += tjz[k];
    fx -= Fxk;
    fy -= Fyk;
    fz -= Fzk;
    tx += tix[k];
    ty += tiy[k];
    tz += tiz[k];
  }
  if (n > 0) Pfx[a] = fx, Pfy[a] = fy, Pfz[a] = fz, Ptx[a] = tx, Pty[a] = ty, Ptz[a] = tz;
  virial = {v0, v1, v2, v3, v4, v5};
  omax = om;
  opair = op;
}

/// Energy budget, before law l: the shared sums it will add to.
WETDEM_PHASE void energy_before(ChunkScratch& s, std::size_t n) {
  const double* src[7] = {s.fn, s.ftx, s.fty, s.ftz, s.mx, s.my, s.mz};
  for (int a = 0; a < 7; ++a) std::copy(src[a], src[a] + n, s.e_before[a]);
}

/// Energy budget, after law l: its contribution (the shared sums minus what
/// they were before it) as a force on j and torques on i and j, its work over
/// the step — the trapezoid of its last and current force and torques over
/// the step's relative displacement and rotations, dt (dv, ω) at the half
/// step, as velocity Verlet moves the grains — and its stored energy.  Its
/// current force and torques replace the last ones in the store's columns.
WETDEM_PHASE void law_energy(const Kernel& K, ChunkScratch& s, std::size_t l, std::size_t n, double u_run[2]) {
  detail::EnergyChunk& e = *s.e_out;
  double u[2] = {0.0, 0.0};  // normal, the other terms
  for (unsigned t = 0; t < kEnergyTerms; ++t)
    for (std::size_t k = 0; k < n; ++k) u[t != kEnergyNormal] += s.e_u[t][k];
  for (int part = 0; part < 2; ++part) {
    e.U[2 * l + part] += u[part] - u_run[part];
    u_run[part] = u[part];
  }
  double* c[kEnergyColumns];
  for (std::size_t q = 0; q < kEnergyColumns; ++q) c[q] = s.hist[K.energy_col + kEnergyColumns * l + q].v;
  double wn = 0.0, wt = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double nx = s.nx[k], ny = s.ny[k], nz = s.nz[k];
    const double fn = s.fn[k] - s.e_before[0][k];
    const double ftx = s.ftx[k] - s.e_before[1][k], fty = s.fty[k] - s.e_before[2][k],
                 ftz = s.ftz[k] - s.e_before[3][k];
    const double mx = s.mx[k] - s.e_before[4][k], my = s.my[k] - s.e_before[5][k], mz = s.mz[k] - s.e_before[6][k];
    // as pair_results(): torque on i −l_i (n × ft) + m, on j −l_j (n × ft) − m
    const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
    const double ls = s.li[k] + s.lj[k], ld = s.li[k] - s.lj[k];
    const double v[kEnergyColumns] = {fn * nx, fn * ny, fn * nz, ftx, fty, ftz, -ls * cx, -ls * cy, -ls * cz,
                                      -ld * cx + 2.0 * mx, -ld * cy + 2.0 * my, -ld * cz + 2.0 * mz};
    const double x[kEnergyColumns] = {s.dvx[k], s.dvy[k], s.dvz[k], s.dvx[k], s.dvy[k], s.dvz[k],
                                      s.wmx[k], s.wmy[k], s.wmz[k], 0.5 * s.wrx[k], 0.5 * s.wry[k], 0.5 * s.wrz[k]};
    for (std::size_t q = 0; q < 3; ++q) {
      wn += (c[q][k] + v[q]) * x[q];
      c[q][k] = v[q];
    }
    for (std::size_t q = 3; q < kEnergyColumns; ++q) {
      wt += (c[q][k] + v[q]) * x[q];
      c[q][k] = v[q];
    }
  }
  if (K.energy_step) {
    e.W[2 * l] += 0.5 * K.dt * wn;
    e.W[2 * l + 1] += 0.5 * K.dt * wt;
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

}  // namespace

#if WETDEM_AVX512
/// The packed copies of the j grains of the chunk that starts at pair p0,
/// asked for one chunk ahead: the i grains follow one another, the j grains
/// are scattered (in a team, many of them in another core's cache, just
/// written by its kick-drift pass).  A hint: no value depends on it.
void prefetch_partners(const Kernel& K, std::size_t p0) {
  const std::size_t p1 = std::min(K.npairs, p0 + kChunk);
  for (std::size_t p = p0; p < p1; ++p) {
    const std::size_t g = K.cj[p];
    _mm_prefetch(reinterpret_cast<const char*>(K.pos + 4 * g), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(K.kin + 8 * g), _MM_HINT_T0);
  }
}
#endif

/// One chunk: reach, batch, laws, results (see wetdem/system.hpp).
void evaluate_chunk(const Kernel& K, const std::vector<LawSlot>& laws, ChunkScratch& cs, std::size_t chunk,
                    detail::ChunkResult& out, const GrainSums& sums, std::uint32_t store_before,
                    detail::EnergyChunk* energy) {
  const std::size_t p0 = chunk * kChunk;
  const std::size_t m = std::min(kChunk, K.npairs - p0);
  cs.e_out = energy;
  if (energy != nullptr) {
    energy->W.assign(2 * laws.size(), 0.0);
    energy->U.assign(2 * laws.size(), 0.0);
    energy->Ut = {};
  }
  std::size_t n;
#if WETDEM_AVX512
  if (K.vector_path) {
    if (K.prefetch) prefetch_partners(K, p0 + 2 * kChunk);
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
#if WETDEM_AVX512
    if (K.vector_path)
      load_history_avx512(K, cs, p0, m, n16);
    else
#endif
      load_history(K, cs, n16);
    cs.batch.n = n;
    cs.batch.dt = K.dt;
    if (energy == nullptr) {
      cs.batch.energy = nullptr;
      for (std::size_t l = 0; l < laws.size(); ++l) {
        cs.batch.hist = cs.law_hist[l].data();
        laws[l].law->compute(cs.batch);
      }
    } else {  // the same, with each law's energy (law_energy)
      cs.batch.energy = cs.e_ptr;
      for (auto& a : cs.e_u) std::fill(a, a + n, 0.0);
      double u_run[2] = {0.0, 0.0};
      for (std::size_t l = 0; l < laws.size(); ++l) {
        cs.batch.hist = cs.law_hist[l].data();
        energy_before(cs, n);
        laws[l].law->compute(cs.batch);
        law_energy(K, cs, l, n, u_run);
      }
      for (unsigned t = 0; t < kEnergyTerms; ++t)
        for (std::size_t k = 0; k < n; ++k) energy->Ut[t] += cs.e_u[t][k];
    }
#if WETDEM_AVX512
    if (K.vector_path)
      save_history_avx512(K, cs, p0, m);
    else
#endif
      save_history(K, cs, n);
  }
  const ChunkStats st = pair_results(cs, n);
#if WETDEM_AVX512
  if (K.vector_path) {
    store_state_avx512(K, cs, p0, m);
    if (store_before > 0) store_forces_avx512(K, cs, p0, m, store_before);
  } else
#endif
  {
    store_state(K, cs, n);
    if (store_before > 0) store_forces(K, cs, p0, m, n);
  }
  virial_and_sums(sums, cs, n, out.virial, out.omax, out.opair);
  out.counts = {st.touching, st.distant, st.sliding, n};
  out.kmax = st.kmax;
}

void pack_grains(const Particles& P, PackedPos* pos, PackedKin* kin, std::size_t g0, std::size_t g1) {
  for (std::size_t g = g0; g < g1; ++g) {
    pos[g] = {{P.sx[g], P.sy[g], P.sz[g], P.radius[g]}};
    kin[g] = {{P.vx[g], P.vy[g], P.vz[g], P.wx[g], P.wy[g], P.wz[g], P.mass[g], 0.0}};
  }
}

bool vector_path_compiled() {
#if WETDEM_AVX512
  return true;
#else
  return false;
#endif
}

}  // namespace wetdem::pipeline
