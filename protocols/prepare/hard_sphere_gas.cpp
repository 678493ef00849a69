// protocols/prepare/hard_sphere_gas.cpp — Lubachevsky–Stillinger growth.
//
// Event-driven ("collision-driven") molecular dynamics of growing hard
// spheres (Lubachevsky & Stillinger, J. Stat. Phys. 60, 561 (1990); Donev,
// Torquato & Stillinger, J. Comput. Phys. 202, 737 (2005)).
//
// Units inside the simulation: lengths as given (the radii), mean mass 1,
// thermal velocity sqrt(T/m̄) = d̄ (the mean final diameter) per unit time, so
// one time unit is the time a thermal particle needs to fly one diameter.
// λ(t) = γ t; the spheres reach their final size at t = 1/γ.
//
// State of a particle: position at its own last update time t_i (positions are
// advanced lazily, only when the particle takes part in an event), velocity,
// cell, and an event counter that is incremented whenever its trajectory or
// its cell changes.  Every prediction pushed into the heap carries the counters
// of the particles involved; a popped event whose counters no longer match is
// stale and skipped (lazy deletion).  When a particle's state changes it is
// re-predicted against every particle of the 27 surrounding cells, so every
// pair is always predicted from the latest state of both.
//
// Periodic images: the grid has nc ≥ 3 cells per axis, so the 27 cells around
// a cell are distinct and each neighbour appears once, with the image shift
// given by the cell offset.  A cube too small for 3 cells is handled as a
// single cell (nc = 1) whose 27 "neighbour cells" are its own images: every
// other particle is then tested in all 27 images, and crossing a face of the
// cube is the cell-transfer event, so positions stay in [0, L).
#include "hard_sphere_gas.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "wetdem/random.hpp"

namespace wetdem::prep {
namespace {

using Vec3 = std::array<double, 3>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr double kMaxPhi = 0.55;
constexpr double kDefaultGrowthRate = 0.02;
// Growth is run to λ = 1 + kLambdaOvershoot and the spheres are then shrunk to
// λ = 1: every gap becomes ≥ ~kLambdaOvershoot (R_i + R_j) instead of ± rounding.
constexpr double kLambdaOvershoot = 1e-9;
// Cells are at least (1 + kCellMargin) × the largest diameter at the overshoot,
// which absorbs the rounding of positions near cell faces.
constexpr double kCellMargin = 1e-6;
// Rescale the velocities when the kinetic energy exceeds the target by this.
constexpr double kHeatingTolerance = 0.05;
// At most this many cells per particle (very dilute systems).
constexpr long kMaxCellsPerParticle = 16;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }


// The 27 cell offsets (dx, dy, dz) ∈ {−1, 0, 1}³, offset o = (dx+1) + 3 (dy+1) + 9 (dz+1).
struct OffsetTable {
  int d[27][3];
  constexpr OffsetTable() : d() {
    for (int o = 0; o < 27; ++o) {
      d[o][0] = o % 3 - 1;
      d[o][1] = (o / 3) % 3 - 1;
      d[o][2] = o / 9 - 1;
    }
  }
  constexpr const int* operator[](int o) const { return d[o]; }
};
constexpr OffsetTable kOffsets;

// ---------------------------------------------------------------------------
// Cubic periodic grid of nc³ cells of edge w = L/nc (nc ≥ 3, or nc = 1).
struct CellGrid {
  int nc = 1;
  double L = 0.0, w = 0.0;

  /// Grid whose cells are at least `min_width` wide, with at most about
  /// `max_cells` cells.
  static CellGrid make(double L, double min_width, long max_cells) {
    CellGrid g;
    g.L = L;
    long nc = static_cast<long>(std::floor(L / min_width));
    const long cap = std::max(1L, static_cast<long>(std::cbrt(static_cast<double>(max_cells))));
    nc = std::min(nc, cap);
    g.nc = nc >= 3 ? static_cast<int>(nc) : 1;
    g.w = L / g.nc;
    return g;
  }
  int cells() const { return nc * nc * nc; }
  int coord(double x) const {
    const int c = static_cast<int>(std::floor(x / w));
    return std::clamp(c, 0, nc - 1);
  }
  int index(int cx, int cy, int cz) const { return (cz * nc + cy) * nc + cx; }
  /// Neighbour `o` (0..26) of cell c: its index and the image shift to add to
  /// the positions of its members so that they lie next to cell c.
  int neighbour(const std::array<int, 3>& c, int o, Vec3& shift) const {
    int n[3];
    for (int k = 0; k < 3; ++k) {
      n[k] = c[k] + kOffsets[o][k];
      shift[k] = 0.0;
      if (n[k] < 0) {
        n[k] += nc;
        shift[k] = -L;
      } else if (n[k] >= nc) {
        n[k] -= nc;
        shift[k] = L;
      }
    }
    return index(n[0], n[1], n[2]);
  }
};

/// x wrapped into [0, L).
double wrap(double x, double L) {
  x -= L * std::floor(x / L);
  if (x >= L) x = 0.0;  // -tiny + L rounds to L
  return x;
}

// ---------------------------------------------------------------------------
// Contact time of two growing spheres.  Relative position dr, relative
// velocity dv, contact distance σ(τ) = σ0 + ṡ τ.  With
//   A = dv² − ṡ²,  B = dr·dv − σ0 ṡ,  C = dr² − σ0²,
// contact is the root of A τ² + 2 B τ + C = 0 where the gap |dr| − σ changes
// sign from + to −.  Returns the earliest such τ ≥ 0, +inf if there is none.
// C ≤ 0 (touching, up to rounding) with B < 0 (approaching) collides now.
double contact_time(const Vec3& dr, const Vec3& dv, double sigma0, double sdot) {
  const double B = dot(dr, dv) - sigma0 * sdot;
  const double A = dot(dv, dv) - sdot * sdot;
  if (B >= 0.0 && A >= 0.0) return kInf;  // separating for ever
  const double C = dot(dr, dr) - sigma0 * sigma0;
  if (B < 0.0) {
    if (C <= 0.0) return 0.0;
    const double D = B * B - A * C;
    if (D < 0.0) return kInf;  // (A > 0) miss
    return C / (-B + std::sqrt(D));  // smaller root, cancellation-free form
  }
  // B ≥ 0, A < 0: growth outruns the relative motion; the later root.
  const double D = std::max(B * B - A * C, 0.0);
  return (B + std::sqrt(D)) / (-A);
}

// ---------------------------------------------------------------------------
struct Event {
  double t;
  int i;
  int j;              // partner, or -1 for a cell transfer
  std::uint32_t ci;   // counter of i when predicted
  std::uint32_t cj;   // counter of j when predicted
  int code;           // collision: neighbour-cell offset of j seen from i; transfer: 2·axis + (v > 0)
};
struct LaterFirst {
  bool operator()(const Event& a, const Event& b) const { return a.t > b.t; }
};

// The event-driven growth simulation.
class GrowingSpheres {
 public:
  GrowingSpheres(const std::vector<double>& radii, double L, double growth_rate, long max_collisions,
                 std::uint64_t seed);
  void run();
  /// Positions wrapped into [0, L) at the end of the run.
  void positions(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z) const;
  long collisions() const { return collisions_; }

 private:
  void initialise(std::uint64_t seed);
  void rebuild_events();
  void schedule_transfer(int i);
  void predict_collisions(int i, int skip, bool only_higher);
  void push(const Event& e);
  void compact_heap();
  bool is_valid(const Event& e) const;
  void collide(const Event& e);
  void transfer(const Event& e);
  void rescale_velocities();
  void advance(int i);
  void advance_all();
  Vec3 position_now(int i) const {
    const double dt = t_now_ - p_[i].t;
    return {p_[i].x[0] + p_[i].v[0] * dt, p_[i].x[1] + p_[i].v[1] * dt, p_[i].x[2] + p_[i].v[2] * dt};
  }
  double lambda(double t) const { return growth_ * t; }
  double kinetic_energy() const;
  void insert_in_cell(int i);
  void remove_from_cell(int i);

  int n_;
  CellGrid grid_;
  double growth_;                 // dλ/dt
  long max_collisions_;
  double t_now_ = 0.0, t_stop_;
  double ke_ = 0.0, ke_target_ = 0.0;
  long collisions_ = 0;

  std::vector<double> r_, m_;     // final radii, masses
  // Free flight of each particle (one cache line): position x at time t,
  // velocity v, time of the next cell transfer (≤ t_stop_).
  struct Flight {
    Vec3 x, v;
    double t, t_transfer;
  };
  std::vector<Flight> p_;
  std::vector<std::uint32_t> count_;
  std::vector<std::array<int, 3>> cell_;
  std::vector<int> slot_;         // index of i in members_[its cell]
  std::vector<std::vector<int>> members_;
  std::vector<Event> heap_;
  std::size_t heap_compact_size_;
};

GrowingSpheres::GrowingSpheres(const std::vector<double>& radii, double L, double growth_rate,
                               long max_collisions, std::uint64_t seed)
    : n_(static_cast<int>(radii.size())), max_collisions_(max_collisions), r_(radii) {
  const double rmax = *std::max_element(r_.begin(), r_.end());
  const double lambda_end = 1.0 + kLambdaOvershoot;
  grid_ = CellGrid::make(L, 2.0 * rmax * lambda_end * (1.0 + kCellMargin), kMaxCellsPerParticle * n_);

  double rmean = 0.0;
  for (double r : r_) rmean += r;
  rmean /= n_;
  // dλ/dt = γ: a mean diameter 2 r̄ grows at γ × the thermal velocity (2 r̄ per unit time).
  growth_ = growth_rate;
  t_stop_ = lambda_end / growth_;

  double r3mean = 0.0;
  for (double r : r_) r3mean += r * r * r;
  r3mean /= n_;
  m_.resize(n_);
  for (int i = 0; i < n_; ++i) m_[i] = r_[i] * r_[i] * r_[i] / r3mean;  // mass ∝ volume, mean 1

  const double vth = 2.0 * rmean;
  ke_target_ = 1.5 * n_ * vth * vth;  // (3/2) N T with T = m̄ vth²
  heap_compact_size_ = 32 * static_cast<std::size_t>(n_);
  initialise(seed);
}

// Random positions (points: λ(0) = 0), Gaussian velocities of variance T/m_i,
// zero total momentum, kinetic energy exactly ke_target_.
void GrowingSpheres::initialise(std::uint64_t seed) {
  Rng rng(seed);  // wetdem/random.hpp, the project's one generator
  p_.assign(n_, Flight{});
  for (int i = 0; i < n_; ++i)
    for (int k = 0; k < 3; ++k) p_[i].x[k] = grid_.L * rng.uniform();
  const double vth = std::sqrt(ke_target_ / (1.5 * n_));
  Vec3 p = {0, 0, 0};
  double mtot = 0.0;
  for (int i = 0; i < n_; ++i) {
    for (int k = 0; k < 3; ++k) {
      p_[i].v[k] = vth / std::sqrt(m_[i]) * rng.normal();
      p[k] += m_[i] * p_[i].v[k];
    }
    mtot += m_[i];
  }
  for (int i = 0; i < n_; ++i)
    for (int k = 0; k < 3; ++k) p_[i].v[k] -= p[k] / mtot;
  if (n_ == 1) p_[0].v = {vth, 0.0, 0.0};  // zero momentum would leave it at rest: nothing to rescale
  rescale_velocities();

  count_.assign(n_, 0);
  cell_.resize(n_);
  slot_.resize(n_);
  members_.assign(grid_.cells(), {});
  for (int i = 0; i < n_; ++i) {
    for (int k = 0; k < 3; ++k) cell_[i][k] = grid_.coord(p_[i].x[k]);
    insert_in_cell(i);
  }
}

void GrowingSpheres::insert_in_cell(int i) {
  auto& list = members_[grid_.index(cell_[i][0], cell_[i][1], cell_[i][2])];
  slot_[i] = static_cast<int>(list.size());
  list.push_back(i);
}

void GrowingSpheres::remove_from_cell(int i) {
  auto& list = members_[grid_.index(cell_[i][0], cell_[i][1], cell_[i][2])];
  const int last = list.back();
  list[slot_[i]] = last;
  slot_[last] = slot_[i];
  list.pop_back();
}

void GrowingSpheres::advance(int i) {
  p_[i].x = position_now(i);
  p_[i].t = t_now_;
}

void GrowingSpheres::advance_all() {
  for (int i = 0; i < n_; ++i) advance(i);
}

double GrowingSpheres::kinetic_energy() const {
  double ke = 0.0;
  for (int i = 0; i < n_; ++i) ke += 0.5 * m_[i] * dot(p_[i].v, p_[i].v);
  return ke;
}

void GrowingSpheres::rescale_velocities() {
  const double f = std::sqrt(ke_target_ / kinetic_energy());
  for (auto& q : p_)
    for (double& c : q.v) c *= f;
  ke_ = kinetic_energy();
}

void GrowingSpheres::push(const Event& e) {
  heap_.push_back(e);
  std::push_heap(heap_.begin(), heap_.end(), LaterFirst{});
}

bool GrowingSpheres::is_valid(const Event& e) const {
  return e.ci == count_[e.i] && (e.j < 0 || e.cj == count_[e.j]);
}

// Drops the stale entries when the heap has grown large (lazy deletion keeps
// them until popped); O(heap size), rare.
void GrowingSpheres::compact_heap() {
  heap_.erase(std::remove_if(heap_.begin(), heap_.end(), [this](const Event& e) { return !is_valid(e); }),
              heap_.end());
  std::make_heap(heap_.begin(), heap_.end(), LaterFirst{});
  heap_compact_size_ = std::max(heap_compact_size_, 2 * heap_.size());
}

// Next cell transfer of i: the first face of its cell that the centre
// reaches.  Stored in p_[i].t_transfer (capped at t_stop_) and pushed.
void GrowingSpheres::schedule_transfer(int i) {
  const Vec3 pi = position_now(i);
  double tau = kInf;
  int code = -1;
  for (int k = 0; k < 3; ++k) {
    const double v = p_[i].v[k];
    if (v == 0.0) continue;
    const double face = (cell_[i][k] + (v > 0.0 ? 1 : 0)) * grid_.w;
    const double tk = std::max((face - pi[k]) / v, 0.0);
    if (tk < tau) {
      tau = tk;
      code = 2 * k + (v > 0.0 ? 1 : 0);
    }
  }
  p_[i].t_transfer = std::min(t_now_ + tau, t_stop_);
  if (code >= 0 && t_now_ + tau < t_stop_) push({t_now_ + tau, i, -1, count_[i], 0, code});
}

// Predicts, from the current time, the collisions of i with every particle of
// the 27 surrounding cells (except `skip`; only j > i if `only_higher`).
// A collision later than the next transfer of i or of j is not stored: that
// transfer invalidates it and re-predicts the pair anyway (this keeps the heap
// small).  t_transfer must be up to date for i and its neighbours.
void GrowingSpheres::predict_collisions(int i, int skip, bool only_higher) {
  const Vec3 pi = position_now(i);
  const double lam = lambda(t_now_);
  for (int o = 0; o < 27; ++o) {
    Vec3 shift;
    const int c = grid_.neighbour(cell_[i], o, shift);
    for (int j : members_[c]) {
      if (j == i || j == skip || (only_higher && j < i)) continue;
      const Vec3 pj = position_now(j);
      const Vec3 dr = {pj[0] + shift[0] - pi[0], pj[1] + shift[1] - pi[1], pj[2] + shift[2] - pi[2]};
      const Vec3 dv = {p_[j].v[0] - p_[i].v[0], p_[j].v[1] - p_[i].v[1], p_[j].v[2] - p_[i].v[2]};
      const double rsum = r_[i] + r_[j];
      const double t = t_now_ + contact_time(dr, dv, lam * rsum, growth_ * rsum);
      if (t < std::min(p_[i].t_transfer, p_[j].t_transfer)) push({t, i, j, count_[i], count_[j], o});
    }
  }
}

// All events from scratch (start, and after each velocity rescaling).
void GrowingSpheres::rebuild_events() {
  heap_.clear();
  for (int i = 0; i < n_; ++i) {
    ++count_[i];
    schedule_transfer(i);
  }
  for (int i = 0; i < n_; ++i) predict_collisions(i, -1, true);
}

// Binary collision at contact.  With n the unit vector from i to j,
// u_n = (v_j − v_i)·n and ṡ = dσ_ij/dt, the collision is elastic in the frame
// of the growing surfaces: u_n − ṡ → −(u_n − ṡ), i.e. a normal impulse giving
// Δu_n = 2 (ṡ − u_n) > 0 shared in inverse proportion to the masses.  The
// spheres then separate faster than they grow (Lubachevsky–Stillinger); the
// extra 2ṡ heats the gas, hence the velocity rescaling.
void GrowingSpheres::collide(const Event& e) {
  const int i = e.i, j = e.j;
  advance(i);
  advance(j);
  Vec3 shift;
  grid_.neighbour(cell_[i], e.code, shift);
  Vec3 n = {p_[j].x[0] + shift[0] - p_[i].x[0], p_[j].x[1] + shift[1] - p_[i].x[1],
            p_[j].x[2] + shift[2] - p_[i].x[2]};
  const double dist = std::sqrt(dot(n, n));
  for (double& c : n) c /= dist;
  const Vec3 dv = {p_[j].v[0] - p_[i].v[0], p_[j].v[1] - p_[i].v[1], p_[j].v[2] - p_[i].v[2]};
  const double un = dot(dv, n);
  const double sdot = growth_ * (r_[i] + r_[j]);
  if (un < sdot) {  // surfaces approach (always, up to rounding)
    const double du = 2.0 * (sdot - un);
    const double mi = m_[i], mj = m_[j];
    const double ke_before = 0.5 * (mi * dot(p_[i].v, p_[i].v) + mj * dot(p_[j].v, p_[j].v));
    for (int k = 0; k < 3; ++k) {
      p_[i].v[k] -= mj / (mi + mj) * du * n[k];
      p_[j].v[k] += mi / (mi + mj) * du * n[k];
    }
    ke_ += 0.5 * (mi * dot(p_[i].v, p_[i].v) + mj * dot(p_[j].v, p_[j].v)) - ke_before;
  }
  ++count_[i];
  ++count_[j];
  schedule_transfer(i);
  schedule_transfer(j);
  predict_collisions(i, -1, false);
  predict_collisions(j, i, false);  // the pair (i, j) itself was just predicted from i
}

// The centre of i reaches a face of its cell: move it to the next cell
// (wrapping through the periodic boundary) and predict its new neighbourhood.
void GrowingSpheres::transfer(const Event& e) {
  const int i = e.i;
  advance(i);
  remove_from_cell(i);
  const int k = e.code / 2;
  int c = cell_[i][k] + (e.code % 2 == 1 ? 1 : -1);
  if (c < 0) {
    c += grid_.nc;
    p_[i].x[k] += grid_.L;
  } else if (c >= grid_.nc) {
    c -= grid_.nc;
    p_[i].x[k] -= grid_.L;
  }
  cell_[i][k] = c;
  insert_in_cell(i);
  ++count_[i];
  schedule_transfer(i);
  predict_collisions(i, -1, false);
}

void GrowingSpheres::run() {
  rebuild_events();
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), LaterFirst{});
    const Event e = heap_.back();
    heap_.pop_back();
    if (!is_valid(e)) continue;
    t_now_ = e.t;
    if (e.j >= 0) {
      if (++collisions_ > max_collisions_) {
        std::ostringstream msg;
        msg << "make_hard_sphere_gas: more than max_events = " << max_collisions_
            << " collisions before reaching the target (growth stopped at phi/phi_target = "
            << std::pow(lambda(t_now_), 3)
            << "); the packing may have jammed: use a smaller growth_rate or more spheres, or raise max_events";
        throw std::runtime_error(msg.str());
      }
      collide(e);
    } else {
      transfer(e);
    }
    if (ke_ > (1.0 + kHeatingTolerance) * ke_target_) {
      advance_all();
      rescale_velocities();
      rebuild_events();
    } else if (heap_.size() > heap_compact_size_) {
      compact_heap();
    }
  }
  // No event left before t_stop_: fly everybody to λ = 1 + kLambdaOvershoot.
  t_now_ = t_stop_;
  advance_all();
}

void GrowingSpheres::positions(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z) const {
  x.resize(n_);
  y.resize(n_);
  z.resize(n_);
  for (int i = 0; i < n_; ++i) {
    x[i] = wrap(p_[i].x[0], grid_.L);
    y[i] = wrap(p_[i].x[1], grid_.L);
    z[i] = wrap(p_[i].x[2], grid_.L);
  }
}

// ---------------------------------------------------------------------------
void validate(const std::vector<double>& radii, const HardSphereGasOptions& opt) {
  if (radii.empty()) throw std::invalid_argument("make_hard_sphere_gas: radii is empty");
  for (std::size_t i = 0; i < radii.size(); ++i)
    if (!(radii[i] > 0.0) || !std::isfinite(radii[i]))
      throw std::invalid_argument("make_hard_sphere_gas: radius " + std::to_string(i) +
                                  " is not a positive finite number");
  if (!(opt.phi_target > 0.0 && opt.phi_target <= kMaxPhi))
    throw std::invalid_argument("make_hard_sphere_gas: phi_target must be in (0, 0.55]");
  if (!(opt.growth_rate >= 0.0) || !std::isfinite(opt.growth_rate))
    throw std::invalid_argument("make_hard_sphere_gas: growth_rate must be >= 0 (0 = automatic)");
  if (opt.max_events < 0) throw std::invalid_argument("make_hard_sphere_gas: max_events must be >= 0");
  if (radii.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 64))
    throw std::invalid_argument("make_hard_sphere_gas: too many spheres");
}

// Automatic event bound.  Measured: ≈ 3.8 N/γ collisions at Φ0 = 0.55 (the
// densest allowed), ≈ 2.3 N/γ at 0.45; the bound is ~25× the former plus a
// floor for tiny systems, so it only stops a run that has gone wrong.
long automatic_event_bound(std::size_t n, double growth_rate) {
  const double bound = 1e6 + 100.0 * static_cast<double>(n) / growth_rate;
  return static_cast<long>(std::min(bound, 9e18));
}

// ---------------------------------------------------------------------------
// Pair enumeration for the diagnostics: fn(i, j, dr) for every pair i < j and
// every periodic image with a separation vector dr of length < max_range
// (plus some farther ones, which fn must filter).  Cell grid of cells ≥
// max_range; all pairs in all 27 images when the cube holds fewer than 3.
template <class Fn>
void for_each_close_pair(const HardSphereGas& g, double max_range, Fn fn) {
  const int n = static_cast<int>(g.x.size());
  const CellGrid grid = CellGrid::make(g.L, max_range, 8L * n);
  // Bin the particles (counting sort by cell: deterministic order).
  std::vector<int> cell_of(n), start(grid.cells() + 1, 0), order(n);
  std::vector<std::array<int, 3>> coord(n);
  const double* p[3] = {g.x.data(), g.y.data(), g.z.data()};
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) coord[i][k] = grid.coord(wrap(p[k][i], g.L));
    cell_of[i] = grid.index(coord[i][0], coord[i][1], coord[i][2]);
    ++start[cell_of[i] + 1];
  }
  for (int c = 0; c < grid.cells(); ++c) start[c + 1] += start[c];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int i = 0; i < n; ++i) order[fill[cell_of[i]]++] = i;
  }
  for (int i = 0; i < n; ++i) {
    const double xi[3] = {wrap(p[0][i], g.L), wrap(p[1][i], g.L), wrap(p[2][i], g.L)};
    for (int o = 0; o < 27; ++o) {
      Vec3 shift;
      const int c = grid.neighbour(coord[i], o, shift);
      for (int s = start[c]; s < start[c + 1]; ++s) {
        const int j = order[s];
        if (j <= i) continue;
        Vec3 dr;
        for (int k = 0; k < 3; ++k) dr[k] = wrap(p[k][j], g.L) + shift[k] - xi[k];
        if (dot(dr, dr) < max_range * max_range) fn(i, j, dr);
      }
    }
  }
}

void check_sizes(const HardSphereGas& g, const std::vector<double>& radii, const char* who) {
  if (g.x.size() != radii.size() || g.y.size() != radii.size() || g.z.size() != radii.size())
    throw std::invalid_argument(std::string(who) + ": positions and radii differ in size");
  if (!(g.L > 0.0)) throw std::invalid_argument(std::string(who) + ": cell edge L must be > 0");
}

// Associated Legendre functions P_6^m(x), m = 0..6 (standard recurrences,
// Condon–Shortley phase, which |Y_6m|² does not see).
void legendre_p6(double x, double out[7]) {
  const double s = std::sqrt(std::max(0.0, 1.0 - x * x));
  double pmm = 1.0;  // P_m^m = (−1)^m (2m−1)!! s^m
  for (int m = 0; m <= 6; ++m) {
    if (m > 0) pmm *= -(2.0 * m - 1.0) * s;
    // Upward in l: (l−m) P_l^m = (2l−1) x P_{l−1}^m − (l+m−1) P_{l−2}^m, from P_{m−1}^m = 0.
    double prev = 0.0, cur = pmm;
    for (int l = m + 1; l <= 6; ++l) {
      const double next = ((2.0 * l - 1.0) * x * cur - (l + m - 1.0) * prev) / (l - m);
      prev = cur;
      cur = next;
    }
    out[m] = cur;
  }
}

}  // namespace

// ---------------------------------------------------------------------------
HardSphereGas make_hard_sphere_gas(const std::vector<double>& radii, const HardSphereGasOptions& opt) {
  validate(radii, opt);
  const std::size_t n = radii.size();
  double volume = 0.0;
  double rmax = 0.0;
  for (double r : radii) {
    volume += 4.0 / 3.0 * kPi * r * r * r;
    rmax = std::max(rmax, r);
  }
  HardSphereGas g;
  g.L = std::cbrt(volume / opt.phi_target);
  if (g.L < 2.0 * rmax * (1.0 + kLambdaOvershoot) * (1.0 + kCellMargin))
    throw std::invalid_argument(
        "make_hard_sphere_gas: cube edge L = " + std::to_string(g.L) +
        " is smaller than the largest diameter (a sphere would overlap its own image): use more spheres");
  const double growth = opt.growth_rate > 0.0 ? opt.growth_rate : kDefaultGrowthRate;
  const long bound = opt.max_events > 0 ? opt.max_events : automatic_event_bound(n, growth);

  GrowingSpheres sim(radii, g.L, growth, bound, opt.seed);
  sim.run();
  sim.positions(g.x, g.y, g.z);
  g.events = sim.collisions();
  g.phi = volume / (g.L * g.L * g.L);

  // Shrunk from λ = 1 + 1e-9 to 1: every gap is positive; check it anyway.
  const double gap = min_gap_over_radius(g, radii);
  if (!(gap >= 0.0)) {
    std::ostringstream msg;
    msg << "make_hard_sphere_gas: internal error, final configuration overlaps (min gap/R = " << gap << ")";
    throw std::runtime_error(msg.str());
  }
  return g;
}

double min_gap_over_radius(const HardSphereGas& g, const std::vector<double>& radii) {
  check_sizes(g, radii, "min_gap_over_radius");
  const int n = static_cast<int>(radii.size());
  if (n < 2) return kInf;
  const double rmax = *std::max_element(radii.begin(), radii.end());
  auto gap_of = [&](int i, int j, double dist) {
    return (dist - radii[i] - radii[j]) / std::min(radii[i], radii[j]);
  };
  // Pairs closer than 4 R_max: a pair farther apart has a gap/R ≥ 2.
  const double range = 4.0 * rmax;
  double best = kInf;
  for_each_close_pair(g, range, [&](int i, int j, const Vec3& dr) {
    best = std::min(best, gap_of(i, j, std::sqrt(dot(dr, dr))));
  });
  if (best <= 2.0) return best;
  // Very dilute: all pairs, minimum image.
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      Vec3 dr = {g.x[j] - g.x[i], g.y[j] - g.y[i], g.z[j] - g.z[i]};
      for (double& c : dr) c -= g.L * std::round(c / g.L);
      best = std::min(best, gap_of(i, j, std::sqrt(dot(dr, dr))));
    }
  return best;
}

double global_bond_order_q6(const HardSphereGas& g, const std::vector<double>& radii, double neighbour_factor) {
  check_sizes(g, radii, "global_bond_order_q6");
  if (!(neighbour_factor > 0.0)) throw std::invalid_argument("global_bond_order_q6: neighbour_factor must be > 0");
  if (radii.empty()) return 0.0;
  // K_6m = sqrt(13/(4π) (6−m)!/(6+m)!)
  double norm[7];
  for (int m = 0; m <= 6; ++m) {
    double ratio = 1.0;
    for (int k = 6 - m + 1; k <= 6 + m; ++k) ratio /= k;
    norm[m] = std::sqrt(13.0 / (4.0 * kPi) * ratio);
  }
  double re[7] = {0}, im[7] = {0};
  long bonds = 0;
  const double rmax = *std::max_element(radii.begin(), radii.end());
  for_each_close_pair(g, neighbour_factor * 2.0 * rmax, [&](int i, int j, const Vec3& dr) {
    const double cut = neighbour_factor * (radii[i] + radii[j]);
    const double d2 = dot(dr, dr);
    if (d2 >= cut * cut || d2 == 0.0) return;
    const double d = std::sqrt(d2);
    double p[7];
    legendre_p6(dr[2] / d, p);
    const double rho = std::hypot(dr[0], dr[1]);
    const double c1 = rho > 0.0 ? dr[0] / rho : 1.0, s1 = rho > 0.0 ? dr[1] / rho : 0.0;
    double cm = 1.0, sm = 0.0;  // cos mφ, sin mφ
    for (int m = 0; m <= 6; ++m) {
      re[m] += norm[m] * p[m] * cm;
      im[m] += norm[m] * p[m] * sm;
      const double cn = cm * c1 - sm * s1;
      sm = sm * c1 + cm * s1;
      cm = cn;
    }
    ++bonds;
  });
  if (bonds == 0) return 0.0;
  // Σ_{m=−6}^{6} |Q_6m|² with |Q_6,−m| = |Q_6m|.
  double sum = 0.0;
  for (int m = 0; m <= 6; ++m) sum += (m == 0 ? 1.0 : 2.0) * (re[m] * re[m] + im[m] * im[m]);
  sum /= static_cast<double>(bonds) * static_cast<double>(bonds);
  return std::sqrt(4.0 * kPi / 13.0 * sum);
}

}  // namespace wetdem::prep
