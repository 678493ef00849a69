// Linked cells + Verlet list with a skin (see wetdem/neighbour.hpp).
#include "wetdem/neighbour.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "wetdem/system.hpp"

namespace wetdem {
namespace {

double max_radius(const Particles& p) {
  double r = 0.0;
  for (double x : p.radius) r = std::max(r, x);
  return r;
}

}  // namespace

void check_finite_positions(const Particles& p) {
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(p.sx[k]) || !std::isfinite(p.sy[k]) || !std::isfinite(p.sz[k])) {
      std::ostringstream m;
      m << "grain " << p.id[k] << " has a non-finite position (velocity " << p.vx[k] << ", " << p.vy[k] << ", "
        << p.vz[k] << " m/s, force " << p.fx[k] << ", " << p.fy[k] << ", " << p.fz[k]
        << " N): the integration diverged; check the time step and the contact-law parameters";
      throw SimulationError(m.str());
    }
}

bool NeighbourList::needs_rebuild(const Particles& p, const Cell& c) const {
  if (!scannable(p)) return true;
  return needs_rebuild(scan(p, c, 0, p.size()), c);
}

NeighbourList::Scan NeighbourList::scan(const Particles& p, const Cell& c, std::size_t g0, std::size_t g1) const {
  const double Lx = c.L[0], Ly = c.L[1], Lz = c.L[2];
  const double* __restrict sx = p.sx.data();
  const double* __restrict sy = p.sy.data();
  const double* __restrict sz = p.sz.data();
  const double* __restrict rx = ref_sx.data();
  const double* __restrict ry = ref_sy.data();
  const double* __restrict rz = ref_sz.data();
  const double* __restrict rad = p.radius.data();
  // One vectorised pass: the largest displacement since the rebuild, the
  // largest radius, and whether any displacement is NaN (a max drops it).
  double d2max = 0.0, rmax = 0.0;
  std::uint64_t nan = 0;
#pragma omp simd reduction(max : d2max, rmax) reduction(| : nan)
  for (std::size_t k = g0; k < g1; ++k) {
    const double dx = Lx * (sx[k] - rx[k]);
    const double dy = Ly * (sy[k] - ry[k]);
    const double dz = Lz * (sz[k] - rz[k]);
    const double d2 = dx * dx + dy * dy + dz * dz;
    d2max = d2 > d2max ? d2 : d2max;
    rmax = rad[k] > rmax ? rad[k] : rmax;
    nan |= !(d2 == d2);
  }
  return Scan{d2max, rmax, nan != 0};
}

bool NeighbourList::needs_rebuild(const Scan& all, const Cell& c) const {
  if (all.nan) return true;  // rebuild() reports the grain
  double lambda = 1.0;
  for (int a = 0; a < 3; ++a) lambda = std::min(lambda, c.L[a] / ref_L[a]);
  const double rc = 2.0 * all.rmax + range + skin;
  // Written as !(... < skin) so that a NaN displacement asks for a rebuild,
  // which reports it (below) instead of binning garbage.
  return !(2.0 * std::sqrt(all.d2max) + (1.0 - lambda) * rc < skin);
}

void NeighbourList::rebuild(Particles& p, const Cell& c, ContactStore& store) {
  const std::size_t n = p.size();
  check_finite_positions(p);
  // Wrap reduced positions into [0, 1).
  for (auto* s : {&p.sx, &p.sy, &p.sz})
    for (double& x : *s) {
      x -= std::floor(x);
      if (x >= 1.0) x = 0.0;  // -tiny - floor(-tiny) rounds to 1
    }
  const double rmax = max_radius(p);
  const double rc = 2.0 * rmax + range + skin;
  for (int a = 0; a < 3; ++a) {
    if (c.L[a] <= 2.0 * rc) {
      std::ostringstream m;
      m << "periodic cell edge L" << a + 1 << " = " << c.L[a] << " m is not larger than twice the neighbour cut-off "
        << rc << " m (2 R_max + range + skin): the minimum-image convention fails; use more grains or a smaller skin";
      throw SimulationError(m.str());
    }
  }
  ni_.clear();
  nj_.clear();
  nsx_.clear();
  nsy_.clear();
  nsz_.clear();
  bool binned = true;
  for (int a = 0; a < 3; ++a) binned = binned && std::floor(c.L[a] / rc) >= 3.0;
  if (binned)
    candidates_binned(p, c, rmax);
  else
    candidates_all_pairs(p, c);
  store.merge_from(ni_, nj_, nsx_, nsy_, nsz_);
  ref_sx = p.sx;
  ref_sy = p.sy;
  ref_sz = p.sz;
  for (int a = 0; a < 3; ++a) ref_L[a] = c.L[a];
  valid = true;
  ++rebuilds_;
  (void)n;
}

void NeighbourList::candidates_all_pairs(const Particles& p, const Cell& c) {
  const std::size_t n = p.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      const double ds[3] = {p.sx[b] - p.sx[a], p.sy[b] - p.sy[a], p.sz[b] - p.sz[a]};
      std::int8_t sh[3];
      double r2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        sh[k] = static_cast<std::int8_t>(-std::nearbyint(ds[k]));
        const double d = c.L[k] * (ds[k] + sh[k]);
        r2 += d * d;
      }
      const double cut = p.radius[a] + p.radius[b] + range + skin;
      if (r2 < cut * cut) {
        ni_.push_back(static_cast<std::uint32_t>(a));
        nj_.push_back(static_cast<std::uint32_t>(b));
        nsx_.push_back(sh[0]);
        nsy_.push_back(sh[1]);
        nsz_.push_back(sh[2]);
      }
    }
  }
}

void NeighbourList::candidates_binned(const Particles& p, const Cell& c, double /*rmax*/) {
  const std::size_t n = p.size();
  const double rc = 2.0 * *std::max_element(p.radius.begin(), p.radius.end()) + range + skin;
  int nb[3];
  for (int a = 0; a < 3; ++a) nb[a] = static_cast<int>(std::floor(c.L[a] / rc));
  const std::size_t nbins = std::size_t(nb[0]) * nb[1] * nb[2];
  auto bin_coord = [&](double s, int a) {
    int b = static_cast<int>(s * nb[a]);
    return std::min(std::max(b, 0), nb[a] - 1);
  };
  // Counting sort of the grains by bin.
  bin_of_.resize(n);
  bin_start_.assign(nbins + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t b =
        (std::size_t(bin_coord(p.sx[k], 0)) * nb[1] + bin_coord(p.sy[k], 1)) * nb[2] + bin_coord(p.sz[k], 2);
    bin_of_[k] = static_cast<std::uint32_t>(b);
    ++bin_start_[b + 1];
  }
  for (std::size_t b = 0; b < nbins; ++b) bin_start_[b + 1] += bin_start_[b];
  order_.resize(n);
  {
    std::vector<std::uint32_t> fill(bin_start_.begin(), bin_start_.end() - 1);
    for (std::size_t k = 0; k < n; ++k) order_[fill[bin_of_[k]]++] = static_cast<std::uint32_t>(k);
  }
  for (std::size_t a = 0; a < n; ++a) {
    row_.clear();
    const int b0[3] = {bin_coord(p.sx[a], 0), bin_coord(p.sy[a], 1), bin_coord(p.sz[a], 2)};
    for (int ox = -1; ox <= 1; ++ox)
      for (int oy = -1; oy <= 1; ++oy)
        for (int oz = -1; oz <= 1; ++oz) {
          const int o[3] = {ox, oy, oz};
          int bb[3];
          std::int8_t sh[3];
          for (int k = 0; k < 3; ++k) {
            int x = b0[k] + o[k];
            sh[k] = 0;
            if (x < 0) { x += nb[k]; sh[k] = -1; }
            else if (x >= nb[k]) { x -= nb[k]; sh[k] = 1; }
            bb[k] = x;
          }
          const std::size_t b = (std::size_t(bb[0]) * nb[1] + bb[1]) * nb[2] + bb[2];
          for (std::uint32_t q = bin_start_[b]; q < bin_start_[b + 1]; ++q) {
            const std::uint32_t j = order_[q];
            if (j <= a) continue;
            const double dx = c.L[0] * (p.sx[j] + sh[0] - p.sx[a]);
            const double dy = c.L[1] * (p.sy[j] + sh[1] - p.sy[a]);
            const double dz = c.L[2] * (p.sz[j] + sh[2] - p.sz[a]);
            const double cut = p.radius[a] + p.radius[j] + range + skin;
            if (dx * dx + dy * dy + dz * dz < cut * cut) row_.push_back({j, sh[0], sh[1], sh[2]});
          }
        }
    std::sort(row_.begin(), row_.end(), [](const Candidate& u, const Candidate& v) { return u.j < v.j; });
    for (const auto& cand : row_) {
      ni_.push_back(static_cast<std::uint32_t>(a));
      nj_.push_back(cand.j);
      nsx_.push_back(cand.sx);
      nsy_.push_back(cand.sy);
      nsz_.push_back(cand.sz);
    }
  }
}

}  // namespace wetdem
