// The system: laws, neighbour maintenance, the grains' order, the time step,
// stress and other observables (see wetdem/system.hpp).  The force evaluation
// is force_evaluation.cpp; the pair pipeline its threads run, pair_pipeline.cpp.
#include "wetdem/system.hpp"

#include <algorithm>
#include <cmath>

#include "pair_pipeline.hpp"
#include "system_impl.hpp"
#include "wetdem/format.hpp"
#include "wetdem/step_hooks.hpp"

namespace wetdem {

System::System() : impl_(std::make_unique<Impl>()) {}

bool System::vector_path_compiled() { return pipeline::vector_path_compiled(); }
System::~System() = default;

const std::vector<LawSlot>& System::laws() const { return impl_->laws_; }
const Sym3& System::virial() const { return impl_->virial_; }
const InteractionCounts& System::counts() const { return impl_->counts_; }
double System::max_stiffness_over_mass() const { return impl_->max_k_over_m_; }

void check_composition(const std::vector<LawSlot>& laws) {
  static const char* role_names[] = {"normal", "tangential", "rolling"};
  static const unsigned role_bits[] = {kRoleNormal, kRoleTangential, kRoleRolling};
  static const char* quantity_names[] = {"the elastic normal force fn_elastic", "the normal stiffness kn"};
  unsigned provided = 0;
  std::vector<std::string> owner(3);
  static const char* scale_names[kScaleCount] = {"scale gamma cos(theta)", "rupture distance D_r", "Young modulus E",
                                                 "Poisson ratio nu", "normal stiffness K_N"};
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
    const unsigned declared = s.law->scales();
    if (declared & ~kAllScales)
      throw std::invalid_argument("contact law '" + s.name + "' declares a scale this kernel does not know (mask " +
                                  std::to_string(declared) + "): rebuild it against these headers");
    for (int q = 0; q < kScaleCount; ++q) {
      const auto bit = static_cast<LawScale>(1u << q);
      if (!(declared & bit)) continue;
      if (!std::isfinite(s.law->scale(bit)))
        throw std::invalid_argument("contact law '" + s.name + "' declares the " + scale_names[q] +
                                    " but reports " + std::to_string(s.law->scale(bit)));
    }
  }
  if (!laws.empty() && owner[0].empty()) {
    std::string list;
    for (const auto& s : laws) list += (list.empty() ? "" : ", ") + s.name;
    if (laws.size() > 0 && (owner[1].size() || owner[2].size()))
      throw std::invalid_argument("the composition [" + list + "] has a tangential or rolling law but no normal law");
  }
}

void System::set_laws(std::vector<LawSlot> laws) {
  Impl& I = *impl_;
  check_composition(laws);
  contacts = ContactStore{};
  I.column_odd_.clear();
  ++I.laws_generation_;
  std::vector<std::string> seen;
  for (auto& s : laws) {
    std::string prefix = s.name;
    int dup = 1;
    while (std::find(seen.begin(), seen.end(), prefix) != seen.end()) prefix = s.name + "@" + std::to_string(++dup);
    seen.push_back(prefix);
    s.columns.clear();
    for (const auto& col : s.law->history()) {
      s.columns.push_back(contacts.add_column(prefix + "." + col.name));
      I.column_odd_.push_back(col.odd);
    }
  }
  // the energy budget's: each law's last normal and tangential forces on j
  // (odd under i <-> j), the sum (even) and difference (odd) of its torques
  // on i and j (pair_pipeline.cpp, law_energy)
  I.energy_col_ = contacts.n_columns();
  if (I.energy_on_)
    for (const std::string& prefix : seen)
      for (const char* c : {"FN_x", "FN_y", "FN_z", "FT_x", "FT_y", "FT_z", "Ts_x", "Ts_y", "Ts_z", "Td_x", "Td_y",
                            "Td_z"}) {
        contacts.add_column("energy." + prefix + "." + c);
        I.column_odd_.push_back(c[1] != 's');
      }
  I.energy = EnergyBudget{};
  I.laws_ = std::move(laws);
  neighbours.range = list_range();
  neighbours.valid = false;
}

void check_law_replacement(const std::string& name, const ContactLaw& a, const ContactLaw& b) {
  const auto refuse = [&](const std::string& what) {
    throw std::invalid_argument("contact law '" + name + "' cannot be replaced by one with other " + what +
                                ": only its parameters may change during a run");
  };
  if (b.roles() != a.roles()) refuse("roles");
  if (b.provides() != a.provides() || b.needs() != a.needs()) refuse("shared quantities");
  const auto ha = a.history(), hb = b.history();
  bool same = ha.size() == hb.size();
  for (std::size_t c = 0; same && c < ha.size(); ++c) same = ha[c].name == hb[c].name && ha[c].odd == hb[c].odd;
  if (!same) refuse("history columns");
  if (b.scales() != a.scales()) refuse("scales");
  for (int q = 0; q < kScaleCount; ++q) {
    const auto bit = static_cast<LawScale>(1u << q);
    if ((a.scales() & bit) && !(b.scale(bit) == a.scale(bit)))
      refuse("values of the scales the run's reduced units rest on (" + shortest(a.scale(bit)) + " -> " +
             shortest(b.scale(bit)) + ")");
  }
}

void System::replace_law(std::size_t k, std::shared_ptr<const ContactLaw> law) {
  Impl& I = *impl_;
  if (k >= I.laws_.size())
    throw std::invalid_argument("no contact law " + std::to_string(k) + " in a composition of " +
                                std::to_string(I.laws_.size()));
  LawSlot& slot = I.laws_[k];
  if (!law) throw std::invalid_argument("contact law '" + slot.name + "': no replacement given");
  check_law_replacement(slot.name, *slot.law, *law);
  slot.law = std::move(law);
  const double range = list_range();
  if (range != neighbours.range) {
    neighbours.range = range;
    neighbours.valid = false;
  }
}

void System::set_energy_budget(bool on) {
  impl_->energy_on_ = on;
  set_laws(impl_->laws_);
}

bool System::energy_budget() const { return impl_->energy_on_; }
const EnergyBudget& System::energy() const { return impl_->energy; }
void System::restore_energy(const std::vector<double>& saved) { impl_->energy.load(saved); }

double System::list_range() const {
  // The automatic time step evaluates pairs up to skin/4 apart when they
  // close fast (closing_band()): the list must hold them all.
  const double r = interaction_range();
  return time_step.dt > 0.0 ? r : std::max(r, 0.25 * neighbours.skin);
}

double System::interaction_range() const {
  const Impl& I = *impl_;
  double r = 0.0;
  for (const auto& s : I.laws_) r = std::max(r, s.law->range());
  return r;
}

void System::set_skin(double skin) {
  neighbours.skin = skin;
  neighbours.valid = false;
}

void System::spatial_sort(StepHooks* h) {
  Impl& I = *impl_;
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
  if (h != nullptr) h->renumbered(order);
  contacts.renumber(new_index, I.column_odd_);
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
  Impl& I = *impl_;
  if (time_step.dt > 0.0) {
    dt = time_step.dt;
    return;
  }
  double d = time_step.dt_max;
  if (I.max_k_over_m_ > 0.0) d = std::min(d, time_step.fraction / std::sqrt(I.max_k_over_m_));
  // A pair closes by at most half the gap within which pairs are evaluated
  // (compute_forces: the laws' range, or the closing band up to skin/4 —
  // the range the list covers).
  // The closing speed is taken from the current state (the same after a resume).
  const double seen = list_range();
  const double u = closing_speed_bound();
  if (u > 0.0 && seen > 0.0) d = std::min(d, seen / (2.0 * TimeStepPolicy::kDtGrowth * u));
  // Down at once (stability), to kDtMargin below the estimate; up only every
  // kDtRiseInterval steps, when the estimate exceeds dt by kDtRaise.
  if (!(dt > 0.0))
    dt = d;
  else if (d < dt)
    dt = d / TimeStepPolicy::kDtMargin;
  else if (step % TimeStepPolicy::kDtRiseInterval == 0 && d > TimeStepPolicy::kDtRaise * dt)
    dt = std::min(d / TimeStepPolicy::kDtMargin, TimeStepPolicy::kDtGrowth * dt);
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
  Impl& I = *impl_;
  I.virial_ = virial;
  I.counts_ = counts;
  I.max_k_over_m_ = max_k_over_m;
  forces_valid = true;
}

void System::rebuild_pair_indices() {
  Impl& I = *impl_;
  // CSR indices of the pairs by i (contiguous) and by j (transposed), for the gather.
  const std::size_t n = particles.size(), m = contacts.size();
    I.by_i_start_.assign(n + 1, 0);
    I.by_j_start_.assign(n + 1, 0);
    for (std::size_t p = 0; p < m; ++p) {
      ++I.by_i_start_[contacts.i[p] + 1];
      ++I.by_j_start_[contacts.j[p] + 1];
    }
    for (std::size_t g = 0; g < n; ++g) {
      I.by_i_start_[g + 1] += I.by_i_start_[g];
      I.by_j_start_[g + 1] += I.by_j_start_[g];
    }
    I.by_j_pair_.resize(m);
    std::vector<std::uint32_t> fill(I.by_j_start_.begin(), I.by_j_start_.end() - 1);
    for (std::size_t p = 0; p < m; ++p) I.by_j_pair_[fill[contacts.j[p]]++] = static_cast<std::uint32_t>(p);
    // each grain's first pair: where it is j (those come first), else where
    // it is i; and its last: where it is i, else where it is j
    I.pair_ends_.resize(std::max<std::size_t>(2 * n, 1));
    for (std::size_t g = 0; g < n; ++g) {
      const bool as_j = I.by_j_start_[g] < I.by_j_start_[g + 1], as_i = I.by_i_start_[g] < I.by_i_start_[g + 1];
      I.pair_ends_[g] = as_j ? I.by_j_pair_[I.by_j_start_[g]] : as_i ? I.by_i_start_[g] : pipeline::kStoreAll;
      I.pair_ends_[n + g] = as_i ? I.by_i_start_[g + 1] - 1 : as_j ? I.by_j_pair_[I.by_j_start_[g + 1] - 1] : 0u;
    }
}

void System::maintain_neighbours(StepHooks* h) {
  Impl& I = *impl_;
  if (neighbours.needs_rebuild(particles, cell)) {
    check_finite_positions(particles);  // before the sort bins them
    if (sort_interval > 0 && neighbours.rebuilds() - last_sort >= sort_interval) spatial_sort(h);
    neighbours.range = list_range();
    neighbours.rebuild(particles, cell, contacts);
    rebuild_pair_indices();
  }
  if (I.by_i_start_.size() != particles.size() + 1 || I.by_j_pair_.size() != contacts.size()) rebuild_pair_indices();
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
  const Impl& I = *impl_;
  const Sym3 k = kinetic_tensor();
  const double inv = 1.0 / cell.volume();
  Sym3 s;
  for (int c = 0; c < 6; ++c) s[c] = (k[c] + I.virial_[c]) * inv;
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
