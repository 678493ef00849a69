// The system and its force evaluation (see wetdem/system.hpp).
#include "wetdem/system.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace wetdem {

/// Pairs of the store per chunk.  Chunk boundaries are fixed (independent of
/// the thread count), which makes the virial reduction deterministic.
static constexpr std::size_t kChunk = 128;

struct System::Scratch {
  alignas(64) std::uint32_t pair[kChunk], i[kChunk], j[kChunk];
  alignas(64) double nx[kChunk], ny[kChunk], nz[kChunk], r[kChunk], h[kChunk], Rstar[kChunk], mstar[kChunk];
  alignas(64) double li[kChunk], lj[kChunk];
  alignas(64) double dvx[kChunk], dvy[kChunk], dvz[kChunk], vcx[kChunk], vcy[kChunk], vcz[kChunk];
  alignas(64) double wrx[kChunk], wry[kChunk], wrz[kChunk], wmx[kChunk], wmy[kChunk], wmz[kChunk];
  alignas(64) double fn_elastic[kChunk], kn[kChunk], fn[kChunk], ftx[kChunk], fty[kChunk], ftz[kChunk];
  alignas(64) double mx[kChunk], my[kChunk], mz[kChunk];
  alignas(64) std::uint8_t flags[kChunk];
  ContactBatch batch;

  Scratch() {
    ContactBatch& b = batch;
    b.pair = pair; b.i = i; b.j = j;
    b.nx = nx; b.ny = ny; b.nz = nz; b.r = r; b.h = h; b.Rstar = Rstar; b.mstar = mstar;
    b.dvx = dvx; b.dvy = dvy; b.dvz = dvz; b.vcx = vcx; b.vcy = vcy; b.vcz = vcz;
    b.wrx = wrx; b.wry = wry; b.wrz = wrz; b.wmx = wmx; b.wmy = wmy; b.wmz = wmz;
    b.fn_elastic = fn_elastic; b.kn = kn; b.fn = fn; b.ftx = ftx; b.fty = fty; b.ftz = ftz;
    b.mx = mx; b.my = my; b.mz = mz; b.flags = flags;
  }
};

System::System() = default;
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
  law_hist_.clear();
  column_odd_.clear();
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
  neighbours.range = interaction_range();
  neighbours.valid = false;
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

void System::evaluate_chunk(std::size_t chunk, Scratch& s, bool scatter) {
  const std::size_t p0 = chunk * kChunk;
  const std::size_t p1 = std::min(p0 + kChunk, contacts.size());
  Particles& P = particles;
  ContactStore& C = contacts;
  const double L0 = cell.L[0], L1 = cell.L[1], L2 = cell.L[2];
  const double e0 = cell.rate(0), e1 = cell.rate(1), e2 = cell.rate(2);
  const double range = neighbours.range;
  const std::size_t ncol = C.history.size();
  // Raw pointers: the uint8_t stores below would otherwise make the compiler
  // reload every vector's data pointer after each of them (char aliasing).
  const double* __restrict sx = P.sx.data();
  const double* __restrict sy = P.sy.data();
  const double* __restrict sz = P.sz.data();
  const double* __restrict rad = P.radius.data();
  const std::uint32_t* __restrict ci = C.i.data();
  const std::uint32_t* __restrict cj = C.j.data();
  const std::int8_t* __restrict shx = C.shx.data();
  const std::int8_t* __restrict shy = C.shy.data();
  const std::int8_t* __restrict shz = C.shz.data();
  std::uint8_t* __restrict state = C.state.data();

  // 1. the pairs within reach: branch vector, in pair order.
  std::size_t n = 0;
  for (std::size_t p = p0; p < p1; ++p) {
    const std::uint32_t a = ci[p], b = cj[p];
    const double dx = L0 * (sx[b] + shx[p] - sx[a]);
    const double dy = L1 * (sy[b] + shy[p] - sy[a]);
    const double dz = L2 * (sz[b] + shz[p] - sz[a]);
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double reach = rad[a] + rad[b] + range;
    if (r2 < reach * reach) {
      s.pair[n] = static_cast<std::uint32_t>(p);
      s.i[n] = a;
      s.j[n] = b;
      s.nx[n] = dx;  // branch vector for now, normalised below
      s.ny[n] = dy;
      s.nz[n] = dz;
      s.r[n] = r2;
      ++n;
    } else if (state[p] & kInRange) {  // left the reach of every law: history dropped
      for (std::size_t c = 0; c < ncol; ++c) C.history[c][p] = 0.0;
      C.fx[p] = C.fy[p] = C.fz[p] = C.fn[p] = 0.0;
      C.tix[p] = C.tiy[p] = C.tiz[p] = C.tjx[p] = C.tjy[p] = C.tjz[p] = 0.0;
      state[p] = 0;
    }
  }

  // 2. geometry and kinematics of the batch.
  {
    const double* __restrict vx = P.vx.data();
    const double* __restrict vy = P.vy.data();
    const double* __restrict vz = P.vz.data();
    const double* __restrict wx = P.wx.data();
    const double* __restrict wy = P.wy.data();
    const double* __restrict wz = P.wz.data();
    const double* __restrict mass = P.mass.data();
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t a = s.i[k], b = s.j[k];
      const double dx = s.nx[k], dy = s.ny[k], dz = s.nz[k];
      const double r = std::sqrt(s.r[k]);
      const double inv = 1.0 / r;
      const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
      const double Ra = rad[a], Rb = rad[b];
      const double h = Ra + Rb - r;
      const double la = Ra - 0.5 * h, lb = Rb - 0.5 * h;
      const double dvx = vx[b] - vx[a] + e0 * dx;
      const double dvy = vy[b] - vy[a] + e1 * dy;
      const double dvz = vz[b] - vz[a] + e2 * dz;
      const double wax = wx[a], way = wy[a], waz = wz[a], wbx = wx[b], wby = wy[b], wbz = wz[b];
      // lever-weighted spin la w_a + lb w_b, crossed with n
      const double qx = la * wax + lb * wbx, qy = la * way + lb * wby, qz = la * waz + lb * wbz;
      s.nx[k] = nx;
      s.ny[k] = ny;
      s.nz[k] = nz;
      s.r[k] = r;
      s.h[k] = h;
      s.Rstar[k] = Ra * Rb / (Ra + Rb);
      const double ma = mass[a], mb = mass[b];
      s.mstar[k] = ma * mb / (ma + mb);
      s.li[k] = la;
      s.lj[k] = lb;
      s.dvx[k] = dvx;
      s.dvy[k] = dvy;
      s.dvz[k] = dvz;
      s.vcx[k] = dvx - (qy * nz - qz * ny);
      s.vcy[k] = dvy - (qz * nx - qx * nz);
      s.vcz[k] = dvz - (qx * ny - qy * nx);
      s.wrx[k] = wax - wbx;
      s.wry[k] = way - wby;
      s.wrz[k] = waz - wbz;
      s.wmx[k] = 0.5 * (wax + wbx);
      s.wmy[k] = 0.5 * (way + wby);
      s.wmz[k] = 0.5 * (waz + wbz);
      s.fn_elastic[k] = s.kn[k] = s.fn[k] = 0.0;
      s.ftx[k] = s.fty[k] = s.ftz[k] = 0.0;
      s.mx[k] = s.my[k] = s.mz[k] = 0.0;
      s.flags[k] = static_cast<std::uint8_t>(kInRange | (h > 0.0 ? kTouching : 0));
    }
  }

  // 3. every law of the composition, once on the batch.
  s.batch.n = n;
  s.batch.dt = dt;
  if (n > 0)
    for (std::size_t l = 0; l < laws_.size(); ++l) {
      s.batch.hist = law_hist_[l].data();
      laws_[l].law->compute(s.batch);
    }

  // 4. pair forces, torques, virial and statistics.
  double* __restrict Cfx = C.fx.data();
  double* __restrict Cfy = C.fy.data();
  double* __restrict Cfz = C.fz.data();
  double* __restrict Cfn = C.fn.data();
  double* __restrict Ctix = C.tix.data();
  double* __restrict Ctiy = C.tiy.data();
  double* __restrict Ctiz = C.tiz.data();
  double* __restrict Ctjx = C.tjx.data();
  double* __restrict Ctjy = C.tjy.data();
  double* __restrict Ctjz = C.tjz.data();
  double* __restrict Pfx = P.fx.data();
  double* __restrict Pfy = P.fy.data();
  double* __restrict Pfz = P.fz.data();
  double* __restrict Ptx = P.tx.data();
  double* __restrict Pty = P.ty.data();
  double* __restrict Ptz = P.tz.data();
  Sym3 vir{};
  InteractionCounts cnt{};
  double kmax = 0.0, omax = 0.0;
  std::uint32_t opair = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t p = s.pair[k];
    const double nx = s.nx[k], ny = s.ny[k], nz = s.nz[k];
    const double ftx = s.ftx[k], fty = s.fty[k], ftz = s.ftz[k];
    const double fn = s.fn[k];
    const double Fx = fn * nx + ftx, Fy = fn * ny + fty, Fz = fn * nz + ftz;
    // c = n × ft; torque on i: (l_i n) × (−F) = −l_i c; on j: (−l_j n) × F = −l_j c.
    const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
    const double tix = -s.li[k] * cx + s.mx[k], tiy = -s.li[k] * cy + s.my[k], tiz = -s.li[k] * cz + s.mz[k];
    const double tjx = -s.lj[k] * cx - s.mx[k], tjy = -s.lj[k] * cy - s.my[k], tjz = -s.lj[k] * cz - s.mz[k];
    Cfx[p] = Fx;
    Cfy[p] = Fy;
    Cfz[p] = Fz;
    Cfn[p] = fn;
    Ctix[p] = tix;
    Ctiy[p] = tiy;
    Ctiz[p] = tiz;
    Ctjx[p] = tjx;
    Ctjy[p] = tjy;
    Ctjz[p] = tjz;
    if (scatter) {  // serial: straight into the grains, in pair order (see reduce_forces)
      const std::uint32_t a = s.i[k], b = s.j[k];
      Pfx[a] -= Fx;
      Pfy[a] -= Fy;
      Pfz[a] -= Fz;
      Pfx[b] += Fx;
      Pfy[b] += Fy;
      Pfz[b] += Fz;
      Ptx[a] += tix;
      Pty[a] += tiy;
      Ptz[a] += tiz;
      Ptx[b] += tjx;
      Pty[b] += tjy;
      Ptz[b] += tjz;
    }
    const double r = s.r[k];
    const double dx = r * nx, dy = r * ny, dz = r * nz;
    vir[0] += Fx * dx;
    vir[1] += Fy * dy;
    vir[2] += Fz * dz;
    vir[3] += 0.5 * (Fy * dz + Fz * dy);  // symmetric part: F ⊗ r is symmetric only at equilibrium
    vir[4] += 0.5 * (Fx * dz + Fz * dx);
    vir[5] += 0.5 * (Fx * dy + Fy * dx);
    const std::uint8_t f = s.flags[k];
    state[p] = f;
    if (f & kTouching) {
      ++cnt.touching;
      kmax = std::max(kmax, s.kn[k] / s.mstar[k]);
      const double ov = s.h[k] / std::min(rad[s.i[k]], rad[s.j[k]]);
      if (ov > omax) {
        omax = ov;
        opair = p;
      }
    } else if (f & kDistant) {
      ++cnt.distant;
    }
    if (f & kSliding) ++cnt.sliding;
  }
  cnt.in_range = n;
  chunk_virial_[chunk] = vir;
  chunk_counts_[chunk] = cnt;
  chunk_kmax_[chunk] = kmax;
  chunk_overlap_[chunk] = omax;
  chunk_overlap_pair_[chunk] = opair;
}

void System::reduce_forces() {
  Particles& P = particles;
  const ContactStore& C = contacts;
  const std::size_t m = C.size();
  // Parallel gather.  For grain g this adds, in increasing pair index, first
  // the pairs where g is j, then those where g is i: the sequence in which the
  // serial scatter of evaluate_chunk adds them (pairs sorted by (i, j), so
  // every pair (i, g) comes before every pair (g, j)) — hence the same bits
  // for any number of threads.
  const long n = static_cast<long>(P.size());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long g = 0; g < n; ++g) {
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
    for (std::uint32_t q = by_j_start_[g]; q < by_j_start_[g + 1]; ++q) {
      const std::uint32_t p = by_j_pair_[q];
      if (!(C.state[p] & kInRange)) continue;
      fx += C.fx[p];
      fy += C.fy[p];
      fz += C.fz[p];
      tx += C.tjx[p];
      ty += C.tjy[p];
      tz += C.tjz[p];
    }
    for (std::uint32_t p = by_i_start_[g]; p < by_i_start_[g + 1]; ++p) {
      if (!(C.state[p] & kInRange)) continue;
      fx -= C.fx[p];
      fy -= C.fy[p];
      fz -= C.fz[p];
      tx += C.tix[p];
      ty += C.tiy[p];
      tz += C.tiz[p];
    }
    P.fx[g] = fx;
    P.fy[g] = fy;
    P.fz[g] = fz;
    P.tx[g] = tx;
    P.ty[g] = ty;
    P.tz[g] = tz;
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

void System::update_time_step() {
  if (time_step.dt > 0.0) {
    dt = time_step.dt;
    return;
  }
  double d = time_step.dt_max;
  if (max_k_over_m_ > 0.0) d = std::min(d, time_step.fraction / std::sqrt(max_k_over_m_));
  dt = d;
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
  if (neighbours.needs_rebuild(particles, cell)) {
    if (sort_interval > 0 && neighbours.rebuilds() - last_sort >= sort_interval) spatial_sort();
    neighbours.range = interaction_range();
    neighbours.rebuild(particles, cell, contacts);
    rebuild_pair_indices();
  }
  // Per-law pointers to their history columns (the store may have reallocated).
  law_hist_.resize(laws_.size());
  for (std::size_t l = 0; l < laws_.size(); ++l) {
    law_hist_[l].clear();
    for (std::size_t c : laws_[l].columns) law_hist_[l].push_back(contacts.history[c].data());
  }
  const std::size_t nchunks = (contacts.size() + kChunk - 1) / kChunk;
  chunk_virial_.resize(nchunks);
  chunk_counts_.resize(nchunks);
  chunk_kmax_.resize(nchunks);
  chunk_overlap_.resize(nchunks);
  chunk_overlap_pair_.resize(nchunks);
  const int nt = std::max(1, threads);
  while (scratch_.size() < static_cast<std::size_t>(nt)) scratch_.push_back(std::make_unique<Scratch>());

  if (nt == 1) {
    particles.zero_forces();
    for (std::size_t c = 0; c < nchunks; ++c) evaluate_chunk(c, *scratch_[0], true);
  } else {
#pragma omp parallel for schedule(static) num_threads(nt)
    for (long c = 0; c < static_cast<long>(nchunks); ++c) {
#ifdef _OPENMP
      Scratch& s = *scratch_[omp_get_thread_num()];
#else
      Scratch& s = *scratch_[0];
#endif
      evaluate_chunk(static_cast<std::size_t>(c), s, false);
    }
    reduce_forces();
  }

  // Chunk results, combined in chunk order.
  virial_ = Sym3{};
  counts_ = InteractionCounts{};
  max_k_over_m_ = 0.0;
  double omax = 0.0;
  std::uint32_t opair = 0;
  for (std::size_t c = 0; c < nchunks; ++c) {
    for (int k = 0; k < 6; ++k) virial_[k] += chunk_virial_[c][k];
    counts_.touching += chunk_counts_[c].touching;
    counts_.distant += chunk_counts_[c].distant;
    counts_.sliding += chunk_counts_[c].sliding;
    counts_.in_range += chunk_counts_[c].in_range;
    max_k_over_m_ = std::max(max_k_over_m_, chunk_kmax_[c]);
    if (chunk_overlap_[c] > omax) {
      omax = chunk_overlap_[c];
      opair = chunk_overlap_pair_[c];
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
