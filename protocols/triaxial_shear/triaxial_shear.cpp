// `triaxial_shear` — strain-controlled triaxial compression at constant
// lateral stress (docs/strength.md).  From the state the previous stages
// left, the sample is first equilibrated under the isotropic pressure
// P = P_star F0/a² (the criterion of MODEL.md §5; met at once after a
// `compress` level at the same P*), then the edge along `axis` shortens at
// the constant rate ε̇ = I sqrt(P/ρ)/a while the two lateral stresses are held
// at P, up to the axial strain `max_strain`.
//
// Strains are logarithmic, compression positive: ε_a = ln(L_a0/L_a),
// ε_v = ln(Ω0/Ω) (dilatancy < 0), ε_q = ε_a − ε_v/3.  Stresses (eq. 4):
// p = tr σ/3, q = σ_aa − (σ_bb + σ_cc)/2, p* = a² p/F0, q* = a² q/F0.
//
// DIR/<output> (triaxial.csv), one row at the start and one each time ε_a
// passes a multiple of `every`: eps_a,eps_v,q,p,q_over_p,p_star,q_star,e,phi,
// z,zc,zd,I,kinetic_energy,step,time,dt,sigma_xx,sigma_yy,sigma_zz, then the
// fabric columns of support/fabric.hpp (Fc_*, Fc_q, ac, Fm_*, Fm_q, am), and,
// with /output/energy_budget, the budget of the increment since the previous
// row (docs/energy.md; zero in the first row).
// I = ε̇_q a sqrt(ρ/p) is the inertial number reached over the increment
// (ε̇_q from the edges' actual change, p measured).  DIR/<forces>: the
// distribution of the contact normal forces at each row (fabric.hpp).
// DIR/<summary>: one row, the peak of q/p and the critical state, the mean
// (and standard deviation) over the rows with ε_a >= (1 − critical_fraction)
// max_strain; the same in the log.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/equilibrium.hpp"
#include "support/fabric.hpp"
#include "support/rattlers.hpp"
#include "support/support.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::protocols;

const ParamSpec kParams[] = {
    real_param("P_star", "1", 1.0, 0.0, kUnbounded, "lateral (and initial isotropic) reduced stress P* = a^2 P / F0",
               true),
    int_param("axis", 3, 1, 3, "compressed axis"),
    real_param("I", "1", 1e-3, 0.0, 1.0, "inertial number of the imposed rate: eps_dot = I sqrt(P/rho)/a", true),
    real_param("max_strain", "1", 0.30, 0.0, 2.0, "axial strain (logarithmic) at the end of the test", true),
    real_param("every", "1", 0.005, 0.0, 1.0, "axial strain between rows of the table", true),
    real_param("critical_fraction", "1", 1.0 / 3.0, 0.0, 1.0,
               "the critical state is the mean over the last fraction of max_strain", true),
    bool_param("equilibrate", true, "equilibrate under the isotropic P before shearing"),
    int_param("check_every", 100, 1, 1e9, "steps between equilibrium checks"),
    int_param("level_max_steps", 50000000, 1, 1e15, "step budget of the equilibration; exceeded = error"),
    WETDEM_EQUILIBRIUM_PARAMS,
    bool_param("state_files", true, "write a state file (VTK/OVITO) at the start and the end of the shear"),
    text_param("output", "triaxial.csv", "table per strain increment"),
    text_param("summary", "triaxial_summary.csv", "peak and critical state"),
    text_param("forces", "triaxial_forces.csv", "distribution of the contact forces per row (empty: none)"),
};

/// What the summary needs of each row.
enum Col { kEps, kEta, kPs, kQs, kE, kZ, kAc, kI, kCols };
using Kept = std::array<double, kCols>;

struct MeanStd {
  double mean = NAN, std = NAN;
};

MeanStd mean_std(const std::vector<Kept>& rows, std::size_t first, int col) {
  MeanStd m;
  const std::size_t n = rows.size() - std::min(first, rows.size());
  if (n == 0) return m;
  double s = 0;
  for (std::size_t k = first; k < rows.size(); ++k) s += rows[k][col];
  m.mean = s / n;
  double v = 0;
  for (std::size_t k = first; k < rows.size(); ++k) v += (rows[k][col] - m.mean) * (rows[k][col] - m.mean);
  m.std = n > 1 ? std::sqrt(v / (n - 1)) : 0.0;
  return m;
}

bool cohesive(const System& s) {
  for (const LawSlot& l : s.laws())
    if (l.law->roles() & kRoleCohesion) return true;
  return false;
}

class TriaxialShear final : public Protocol {
 public:
  explicit TriaxialShear(const ParamValues& p)
      : Pstar_(p.real("P_star")),
        axis_(static_cast<int>(p.integer("axis")) - 1),
        I_(p.real("I")),
        max_strain_(p.real("max_strain")),
        every_(p.real("every")),
        crit_fraction_(p.real("critical_fraction")),
        equilibrate_(p.flag("equilibrate")),
        check_every_(p.integer("check_every")),
        max_steps_(p.integer("level_max_steps")),
        tol_(EquilibriumTolerances::from(p)),
        state_files_(p.flag("state_files")),
        output_(p.text("output")),
        summary_(p.text("summary")),
        forces_(p.text("forces")) {
    if (every_ > max_strain_) throw ParamError("every", "must be <= max_strain");
  }

  void validate(const Scales& sc) const override {
    if (!std::isfinite(sc.F0) || !(sc.F0 > 0))
      throw ParamError("P_star", "P* = a^2 P / F0 needs F0: add a capillary law or set /scales/F0");
  }

  std::vector<TableSpec> tables() const override {
    std::vector<TableSpec> t = {{output_, header(), true}, {summary_, summary_header()}};
    if (!forces_.empty()) t.push_back({forces_, force_histogram_header({"row", "eps_a"})});
    return t;
  }

  void begin(RunContext& ctx) override {
    validate(ctx.scales());
    if (shearing_) impose_shear(ctx.system(), ctx.scales(), P(ctx.scales()));  // resumed: the same rate
    else if (eq_started_) ctx.system().cell.set_isotropic_pressure(P(ctx.scales()));
  }
  bool done(const System& /*s*/) const override { return finished(); }
  long long check_every() const override { return shearing_ ? next_every_ : eq_started_ ? check_every_ : 1; }
  long long check_origin() const override { return shearing_ ? next_origin_ : eq_started_ ? eq_start_step_ : 0; }

  Verdict check(RunContext& ctx) override {
    System& s = ctx.system();
    const Scales& sc = ctx.scales();
    if (!shearing_) {
      if (!eq_started_) {
        s.cell.set_isotropic_pressure(P(sc));
        eq_start_step_ = s.step;
        eq_started_ = true;
      }
      if (equilibrate_ && !equilibrated(ctx)) return Verdict::Continue;
      start_shear(ctx);
      write_row(ctx, s, sc);
      schedule(s);
      return Verdict::Checkpoint;
    }
    if (eps_a(s) >= next_threshold()) write_row(ctx, s, sc);
    if (finished()) return Verdict::Done;
    schedule(s);
    return Verdict::Continue;
  }

  StageProgress progress(const System& s) const override {
    char buf[256];
    if (!shearing_) {
      std::snprintf(buf, sizeof buf, "triaxial_shear: equilibrating at P*=%.4g | %s | %ld steps", Pstar_,
                    residuals_text_.c_str(), static_cast<long>(s.step - eq_start_step_));
      return {buf};
    }
    std::snprintf(buf, sizeof buf, "triaxial_shear P*=%.4g | eps_a %.4f/%.3g | q/p %.4f", Pstar_, eps_a(s),
                  max_strain_, rows_.empty() ? NAN : rows_.back()[kEta]);
    return {buf, (max_strain_ - eps_a(s)) / (edot_ * std::max(s.dt, 1e-300))};
  }

  void end(RunContext& ctx) override {
    if (state_files_) ctx.write_state("triaxial_end", double(ctx.system().step));
    summarise(ctx, ctx.table(summary_));
  }

  StateRecord save_state() const override {
    StateRecord r;
    r.set_flag("shearing", shearing_);
    r.set_flag("eq_started", eq_started_);
    r.set_integer("eq_start_step", eq_start_step_);
    r.set_reals("L0", {L0_[0], L0_[1], L0_[2]});
    r.set_real("t0", t0_);
    r.set_real("prev_t", prev_t_);
    r.set_real("prev_eps_q", prev_eps_q_);
    r.set_integer("next_origin", next_origin_);
    r.set_integer("next_every", next_every_);
    std::vector<double> rows;
    for (const Kept& k : rows_) rows.insert(rows.end(), k.begin(), k.end());
    r.set_reals("rows", rows);
    return r;
  }
  void load_state(const StateRecord& r) override {
    shearing_ = r.flag("shearing");
    eq_started_ = r.flag("eq_started");
    eq_start_step_ = r.integer("eq_start_step");
    const std::vector<double>& L0 = r.reals("L0");
    for (int a = 0; a < 3; ++a) L0_[a] = L0.at(a);
    t0_ = r.real("t0");
    prev_t_ = r.real("prev_t");
    prev_eps_q_ = r.real("prev_eps_q");
    next_origin_ = r.integer("next_origin");
    next_every_ = r.integer("next_every");
    const std::vector<double>& rows = r.reals("rows");
    rows_.clear();
    for (std::size_t k = 0; k + kCols <= rows.size(); k += kCols) {
      Kept x{};
      std::copy(rows.begin() + k, rows.begin() + k + kCols, x.begin());
      rows_.push_back(x);
    }
  }

 private:
  // -- the equilibration under the isotropic P --
  double P(const Scales& sc) const { return sc.P_from_star(Pstar_); }

  /// One check of the equilibrium criterion (MODEL.md §5; rattlers left out without cohesion).
  bool equilibrated(RunContext& ctx) {
    System& s = ctx.system();
    const Scales& sc = ctx.scales();
    const bool skip_rattlers = !cohesive(s);
    const Backbone b = skip_rattlers ? find_backbone(s, default_min_contacts(s)) : Backbone{};
    const EquilibriumResiduals r = residuals(s, sc, skip_rattlers ? &b.rattler : nullptr);
    if (r.met(tol_)) {
      ctx.log("triaxial_shear: equilibrated at P* = " + num(Pstar_) + " in " + num(s.step - eq_start_step_) +
              " steps");
      return true;
    }
    residuals_text_ = r.text(tol_);
    if (s.step - eq_start_step_ >= max_steps_)
      throw SimulationError("triaxial_shear: the isotropic state at P* = " + num(Pstar_) +
                            " did not reach equilibrium within level_max_steps = " + num(max_steps_) +
                            " steps; residuals " + r.text(tol_) + ". Raise level_max_steps or loosen the tol_*.");
    return false;
  }

  // -- the shear --
  void start_shear(RunContext& ctx) {
    System& s = ctx.system();
    const double P = this->P(ctx.scales());
    L0_ = s.cell.L;
    t0_ = s.time;
    prev_t_ = s.time;
    prev_eps_q_ = 0.0;
    shearing_ = true;
    impose_shear(s, ctx.scales(), P);
    ctx.log("triaxial_shear: P* = " + num(Pstar_) + ", axis " + num(axis_ + 1) + ", I = " + num(I_) +
            " -> strain rate " + num(edot_) + " 1/s, up to eps_a = " + num(max_strain_));
    if (state_files_) ctx.write_state("triaxial_start", double(s.step));
  }

  /// The next check: at the step where eps_a should pass the next row's
  /// threshold (eps_a grows by edot dt per step), or the one after.
  void schedule(const System& s) {
    next_origin_ = s.step;
    const double steps = (next_threshold() - eps_a(s)) / (edot_ * std::max(s.dt, 1e-300));
    next_every_ = std::isfinite(steps) ? std::max<long long>(1, static_cast<long long>(std::floor(steps))) : 1;
  }

  void impose_shear(System& s, const Scales& sc, double P) {
    edot_ = I_ * std::sqrt(P / sc.rho) / sc.a;
    Cell& c = s.cell;
    for (int a = 0; a < 3; ++a) {
      if (a == axis_) {
        c.control[a] = AxisControl::StrainRate;
        c.strain_rate[a] = -edot_;
      } else {
        c.control[a] = AxisControl::Stress;
        c.target_stress[a] = P;
      }
    }
  }

  double eps_a(const System& s) const { return std::log(L0_[axis_] / s.cell.L[axis_]); }
  double eps_v(const System& s) const { return std::log(L0_[0] * L0_[1] * L0_[2] / s.cell.volume()); }
  double next_threshold() const { return std::min(static_cast<double>(rows_.size()) * every_, max_strain_); }
  bool finished() const { return !rows_.empty() && rows_.back()[kEps] >= max_strain_; }

  static std::vector<std::string> header() {
    std::vector<std::string> h = {"eps_a", "eps_v", "q",    "p",    "q_over_p", "p_star",         "q_star",
                                  "e",     "phi",   "z",    "zc",   "zd",       "I",              "kinetic_energy",
                                  "step",  "time",  "dt",   "sigma_xx", "sigma_yy", "sigma_zz"};
    for (std::string& c : fabric_header()) h.push_back(std::move(c));
    return h;
  }

  void write_row(RunContext& ctx, System& s, const Scales& sc) {
    TableOutput& t = ctx.table(output_);
    TableOutput* f = forces_.empty() ? nullptr : &ctx.table(forces_);
    const Sym3 sig = s.stress();
    const int b = (axis_ + 1) % 3, c = (axis_ + 2) % 3;
    const double p = pressure(sig), q = sig[axis_] - 0.5 * (sig[b] + sig[c]);
    const double ea = eps_a(s), ev = eps_v(s), eq = ea - ev / 3.0;
    const double I = s.time > prev_t_ ? (eq - prev_eps_q_) / (s.time - prev_t_) * sc.a * std::sqrt(sc.rho / p) : NAN;
    prev_t_ = s.time;
    prev_eps_q_ = eq;
    const double N = static_cast<double>(s.particles.size());
    const auto& n = s.counts();
    const double phi = s.solid_fraction();
    const NetworkFabric fab = measure_fabric(s);
    const double ps = sc.P_star(p), qs = sc.P_star(q);
    std::vector<std::string> row = {num(ea),  num(ev),  num(q),  num(p),  num(q / p), num(ps), num(qs), num(1 / phi - 1),
                                    num(phi), num(2.0 * (n.touching + n.distant) / N), num(2.0 * n.touching / N),
                                    num(2.0 * n.distant / N), num(I), num(s.kinetic_energy()), num(s.step),
                                    num(s.time - t0_), num(s.dt), num(sig[0]), num(sig[1]), num(sig[2])};
    for (std::string& x : fabric_cells(fab)) row.push_back(std::move(x));
    if (rows_.empty() && s.energy_budget()) s.reset_energy_budget();  // the first row: the shear's start
    t.write_row(row);
    if (s.energy_budget()) s.reset_energy_budget();  // the next row: the budget of its increment
    if (f) write_force_histogram(*f, {num(rows_.size()), num(ea)}, force_histogram(s));
    rows_.push_back({ea, q / p, ps, qs, 1 / phi - 1, 2.0 * (n.touching + n.distant) / N, fab.contacts.anisotropy(), I});
  }

  static constexpr std::pair<const char*, int> kSummaryCols[] = {
      {"q_over_p", kEta}, {"p_star", kPs}, {"q_star", kQs}, {"e", kE}, {"z", kZ}, {"ac", kAc}, {"I", kI}};

  static std::vector<std::string> summary_header() {
    std::vector<std::string> h = {"P_star", "I", "max_strain", "eps_a_peak", "q_over_p_peak", "crit_rows"};
    for (const auto& [name, col] : kSummaryCols) {
      h.push_back(std::string(name) + "_crit");
      h.push_back(std::string(name) + "_crit_std");
    }
    return h;
  }

  void summarise(RunContext& ctx, TableOutput& t) const {
    std::size_t peak = 0;
    for (std::size_t k = 0; k < rows_.size(); ++k)
      if (rows_[k][kEta] > rows_[peak][kEta]) peak = k;
    std::size_t first = rows_.size();
    while (first > 0 && rows_[first - 1][kEps] >= (1.0 - crit_fraction_) * max_strain_ - 1e-12) --first;
    const std::size_t n = rows_.size() - first;
    std::vector<std::string> row = {num(Pstar_), num(I_), num(max_strain_), num(rows_[peak][kEps]),
                                    num(rows_[peak][kEta]), num(n)};
    std::string log = "triaxial_shear: peak q/p = " + num(rows_[peak][kEta]) + " at eps_a = " +
                      num(rows_[peak][kEps]) + "; critical state (" + num(n) + " rows):";
    for (const auto& [name, col] : kSummaryCols) {
      const MeanStd m = mean_std(rows_, first, col);
      row.push_back(num(m.mean));
      row.push_back(num(m.std));
      char buf[96];
      std::snprintf(buf, sizeof buf, " %s = %.4g +- %.2g", name, m.mean, m.std);
      log += buf;
    }
    t.write_row(row);
    ctx.log(log);
  }

  double Pstar_;
  int axis_;
  double I_, max_strain_, every_, crit_fraction_;
  bool equilibrate_;
  long long check_every_, max_steps_;
  EquilibriumTolerances tol_;
  bool state_files_;
  std::string output_, summary_, forces_;
  double edot_ = 0.0;  // from I, P and the scales
  // progress (checkpointed)
  bool shearing_ = false, eq_started_ = false;
  long eq_start_step_ = 0;
  std::array<double, 3> L0_{};
  double t0_ = 0.0;
  double prev_t_ = 0.0, prev_eps_q_ = 0.0;
  std::vector<Kept> rows_;
  long long next_origin_ = 0, next_every_ = 1;  // the shear's next check
  std::string residuals_text_;                  // of the last equilibrium check (progress line)
};

}  // namespace

WETDEM_PROTOCOL("triaxial_shear", "1.0",
                "strain-controlled triaxial compression at constant lateral stress, from an inertial number",
                kParams, TriaxialShear)
