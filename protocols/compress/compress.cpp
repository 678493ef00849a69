// `compress` — MODEL.md §6, paper sec. 3.2: stepwise stress-controlled
// compression and decompression.  P* is multiplied by `factor` (10^(1/4)) per
// level from P_star_min to P_star_max (29 levels for 1e-3 … 1e4), then divided
// back down to P_star_min (28 levels); at each level the run waits for the
// four equilibrium conditions of §5, all at once, and writes one row of
// DIR/curve.csv and the state files.  A level that does not reach equilibrium
// within `level_max_steps` stops the run with an error and writes no row.
//
// Stress paths (the loaded axis is `axis`, P = P* F0 / a²):
//   isotropic   Σ_1 = Σ_2 = Σ_3 = P                      (the paper)
//   oedometric  Σ_axis = P, the other two edges fixed
//   triaxial    Σ_axis = P, the other two at lateral_P_star · F0/a²
//
// curve.csv columns: branch,level,P_star,P,e,phi,z,zc,zd,rattlers,kappa,
//   steps,time,wall_s,sigma_xx,sigma_yy,sigma_zz,L1,L2,L3,dt,z_star,rattlers_star,
//   then the fabric of the contacts and of the menisci (support/fabric.hpp:
//   Fc_xx ... Fc_xy,Fc_q,ac,Fm_xx ... Fm_xy,Fm_q,am), and with
//   /output/energy_budget the budget of the level, from its first step to its
//   equilibrium (docs/energy.md): W_ext,K_trans,...,E_residual
// (e = 1/Φ − 1; z = zc + zd interactions per grain; rattlers = fraction of
// grains without any contact or meniscus; steps and wall_s spent on the level;
// time = simulated time since the start of the stage; z_star = contacts per
// grain of the backbone and rattlers_star = the fraction of rattlers, removed
// recursively with fewer than `min_contacts` contacts: rattlers.hpp).
// DIR/<forces> (forces.csv): the distribution of the contact normal forces
// at each level (fabric.hpp), one row per bin.  Both are measured once per
// level, from the store: no cost to the steps.
//
// Criterion (iv) in a cohesionless packing: a rattler carries no load, and
// the spin of one without contact is damped by nothing (with one contact,
// only by zeta_roll), so its kinetic energy need not decay and a level may
// never end (docs/model-choices.md).  With `kinetic_grains` = non_rattlers,
// (iv) counts the grains of the backbone only, the rattlers being those of z*
// (Agnolin & Roux 2007); auto takes it when no law of the composition is
// cohesive, and all grains (the paper's criterion) when one is.
//
// Two options on how a level is reached and left (absent: the paper's jump
// and end at the criteria).  `ramp_steps` = R: the target P goes linearly
// from the previous level's (before the first, from the measured stress of
// the state the stage starts from) to this level's over the
// level's first R steps, set at every step; the criteria are looked at from
// then on.  `hold_factor` = f: a level whose criteria are met after n steps
// goes on to (1 + f) n steps (rounded up to a check) before its row is
// written, so that e, z, ... are those at the end of the hold, and curve.csv
// ends with steps_met = n and e_met, the void ratio when they were met.
#include <cmath>
#include <cstdio>
#include <sstream>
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
    real_param("P_star_min", "1", 1e-3, 0.0, kUnbounded, "first (and last) reduced pressure P* = a^2 P / F0", true),
    real_param("P_star_max", "1", 1e4, 0.0, kUnbounded, "largest reduced pressure", true),
    real_param("factor", "1", 1.7782794100389228, 1.0, kUnbounded, "P* multiplier between levels (10^(1/4))", true),
    bool_param("unload", true, "decompress back to P_star_min after the loading branch"),
    choice_param("path", "isotropic|oedometric|triaxial", "stress path (see the module's documentation)"),
    int_param("axis", 3, 1, 3, "loaded axis for oedometric and triaxial paths"),
    real_param("lateral_P_star", "1", 1.0, 0.0, kUnbounded, "lateral reduced stress on the triaxial path"),
    int_param("check_every", 100, 1, 1e9, "steps between equilibrium checks"),
    int_param("level_max_steps", 50000000, 1, 1e15, "step budget of one level; exceeded = the run stops with an error"),
    WETDEM_EQUILIBRIUM_PARAMS,
    choice_param("kinetic_grains", "auto|all|non_rattlers",
                 "grains whose kinetic energy counts in (iv); auto: non_rattlers without a cohesive law, else all"),
    int_param("min_contacts", 0, 0, 12,
              "a grain with fewer contacts in the backbone is a rattler (0: 2 with a friction law, 4 without)"),
    optional_int_param("ramp_steps", 0, 1e9,
                       "steps of a linear ramp of P from the previous level's (first level: from the measured stress); absent, 0: a jump"),
    optional_real_param("hold_factor", "1", 0.0, 1e4,
                        "a level goes on for f times the steps it needed after its criteria are met (creep); "
                        "curve.csv then ends with steps_met, e_met; absent, 0: none"),
    bool_param("state_files", true, "write a state file (VTK/OVITO) at every equilibrated level"),
    text_param("output", "curve.csv", "table of the equilibrated levels"),
    text_param("forces", "forces.csv", "distribution of the contact forces per level (empty: none)"),
};

class Compress final : public Protocol {
 public:
  explicit Compress(const ParamValues& p)
      : pmin_(p.real("P_star_min")),
        pmax_(p.real("P_star_max")),
        factor_(p.real("factor")),
        unload_(p.flag("unload")),
        path_(p.text("path")),
        axis_(static_cast<int>(p.integer("axis")) - 1),
        lateral_(p.real("lateral_P_star")),
        check_every_(p.integer("check_every")),
        max_steps_(p.integer("level_max_steps")),
        tol_(EquilibriumTolerances::from(p)),
        kinetic_grains_(p.text("kinetic_grains")),
        min_contacts_(static_cast<int>(p.integer("min_contacts"))),
        ramp_steps_(std::isnan(p.real("ramp_steps")) ? 0 : static_cast<long long>(p.real("ramp_steps"))),
        hold_factor_(std::isnan(p.real("hold_factor")) ? 0.0 : p.real("hold_factor")),
        state_files_(p.flag("state_files")),
        output_(p.text("output")),
        forces_(p.text("forces")) {
    if (pmax_ < pmin_) throw ParamError("P_star_max", "must be >= P_star_min");
    n_load_ = 1 + static_cast<int>(std::floor(std::log(pmax_ / pmin_) / std::log(factor_) + 1e-9));
  }

  void validate(const Scales& sc) const override {
    if (!std::isfinite(sc.F0) || !(sc.F0 > 0))
      throw ParamError("P_star_min", "P* = a^2 P / F0 needs F0: add a capillary law or set /scales/F0");
  }

  std::vector<TableSpec> tables() const override {
    std::vector<std::string> header = {"branch", "level", "P_star", "P", "e", "phi", "z", "zc", "zd", "rattlers",
                                       "kappa", "steps", "time", "wall_s", "sigma_xx", "sigma_yy", "sigma_zz", "L1",
                                       "L2", "L3", "dt", "z_star", "rattlers_star"};
    for (std::string& c : fabric_header()) header.push_back(std::move(c));
    if (hold_factor_ > 0) header.insert(header.end(), {"steps_met", "e_met"});
    std::vector<TableSpec> t = {{output_, header, true}};
    if (!forces_.empty()) t.push_back({forces_, force_histogram_header({"branch", "level", "P_star"})});
    return t;
  }

  /// e and z, zc, zd against P* on a log axis; load solid, unload dashed.
  std::vector<PlotDecl> plots() const override {
    const auto branches = [](const std::string& y, const std::string& title) {
      return std::vector<PlotLine>{{y, title + "load", "branch", "load", false},
                                   {y, title + "unload", "branch", "unload", true}};
    };
    PlotDecl e{"e_vs_logPstar.png", output_, "P_star", "Void ratio vs reduced pressure  [" + output_ + "]",
               "P* = a^2 P / F0", "e = 1/Phi - 1", true, false, branches("e", "")};
    PlotDecl z{"z_vs_logPstar.png", output_, "P_star", "Coordination vs reduced pressure  [" + output_ + "]",
               "P* = a^2 P / F0", "interactions per grain", true, false, {}};
    for (const char* q : {"z", "zc", "zd"})
      for (const PlotLine& l : branches(q, std::string(q) + " ")) z.lines.push_back(l);
    return {e, z};
  }

  void begin(RunContext& ctx) override {
    System& s = ctx.system();
    const Scales& sc = ctx.scales();
    validate(sc);  // also when driven without a Run (tests)
    if (!started_) {
      stage_start_time_ = s.time;
      started_ = true;
      const double top = pmin_ * std::pow(factor_, n_load_ - 1);
      if (std::abs(top - pmax_) > 1e-9 * pmax_)
        ctx.log("compress: P_star_max = " + num(pmax_) + " is not P_star_min x factor^k; the highest level is P* = " +
                num(top));
    }
    min_contacts_used_ = min_contacts_ > 0 ? min_contacts_ : default_min_contacts(s);
    skip_rattlers_ = kinetic_grains_ == "non_rattlers" || (kinetic_grains_ == "auto" && !cohesive(s));
    if (level_started_) resume_level(s, sc);  // mid-level: the same targets
  }
  bool done(const System& /*s*/) const override { return done_ >= total(); }
  long long check_every() const override { return ramping_ ? 1 : check_every_; }
  long long check_origin() const override { return level_start_step_; }

  Verdict check(RunContext& ctx) override {
    System& s = ctx.system();
    const Scales& sc = ctx.scales();
    if (!level_started_) start_level(s, sc);
    if (in_ramp_or_hold(s, sc)) return Verdict::Continue;
    const EquilibriumResiduals r = met_at_ >= 0 ? EquilibriumResiduals{}  // the hold is over
                                   : skip_rattlers_ ? residuals_without_rattlers(s, sc, min_contacts_used_)
                                                    : residuals(s, sc);
    level_wall_ = wall0_ + pace_.seconds();
    if (!r.met(tol_)) {
      residuals_text_ = r.text(tol_);
      if (s.step - level_start_step_ >= max_steps_) {
        throw SimulationError("compress: the level P* = " + num(Pstar()) + " (" + (loading() ? "load" : "unload") +
                              ") did not reach equilibrium within level_max_steps = " + num(max_steps_) +
                              " steps; residuals " + r.text(tol_) +
                              ". Nothing was written for this level. Raise level_max_steps, or check the time "
                              "step, the damping and the cell controller (/cell).");
      }
      return Verdict::Continue;
    }
    if (start_hold(s)) return Verdict::Continue;
    write_row(ctx.table(output_), s, sc, find_backbone(s, min_contacts_used_));
    if (!forces_.empty())
      write_force_histogram(ctx.table(forces_), {loading() ? "load" : "unload", num(rung()), num(Pstar())},
                            force_histogram(s));
    steps_total_ += s.step - level_start_step_;
    level_steps_.push_back(s.step - level_start_step_);
    if (state_files_) {
      char stem[64];
      std::snprintf(stem, sizeof stem, "%s_%02d_Pstar_%.4g", loading() ? "load" : "unload", done_, Pstar());
      ctx.write_state(stem, double(done_));
    }
    ++done_;
    level_started_ = false;
    return Verdict::Checkpoint;
  }

  StageProgress progress(const System& s) const override {
    // ETA: the levels left at the median steps of the last five (support.hpp)
    const long level_steps = s.step - level_start_step_;
    char buf[320];
    std::snprintf(buf, sizeof buf, "compress %s %d/%d P*=%.4g | %s | level %ld steps", loading() ? "load" : "unload",
                  done_ + 1, total(), Pstar(), residuals_text_.c_str(), level_steps);
    return {buf, steps_left(level_steps_, level_steps, total() - done_ - 1)};
  }

  void end(RunContext& ctx) override {
    ctx.log("compress: " + num(total()) + " levels equilibrated, " + num(steps_total_) + " steps");
  }

  StateRecord save_state() const override {
    StateRecord r;
    r.set_flag("started", started_);
    r.set_integer("done", done_);
    r.set_flag("level_started", level_started_);
    r.set_integer("level_start_step", level_start_step_);
    r.set_real("level_wall", level_wall_);
    r.set_real("stage_start_time", stage_start_time_);
    r.set_integer("steps_total", steps_total_);
    r.set_integers("level_steps", std::vector<std::int64_t>(level_steps_.begin(), level_steps_.end()));
    r.set_integer("met_at", met_at_);
    r.set_real("e_met", e_met_);
    r.set_real("P_start", P_start_);
    return r;
  }
  void load_state(const StateRecord& r) override {
    started_ = r.flag("started");
    done_ = static_cast<int>(r.integer("done"));
    level_started_ = r.flag("level_started");
    level_start_step_ = r.integer("level_start_step");
    level_wall_ = r.real("level_wall");
    stage_start_time_ = r.real("stage_start_time");
    steps_total_ = r.integer("steps_total");
    const auto& l = r.integers("level_steps");
    level_steps_.assign(l.begin(), l.end());
    met_at_ = r.has("met_at") ? r.integer("met_at") : -1;  // (not in older checkpoints)
    e_met_ = r.has("e_met") ? r.real("e_met") : 0.0;
    P_start_ = r.has("P_start") ? r.real("P_start") : 0.0;
  }

 private:
  int total() const { return n_load_ + (unload_ ? n_load_ - 1 : 0); }
  bool loading() const { return done_ < n_load_; }
  /// Index of the current level on the P* ladder.
  int rung() const { return loading() ? done_ : 2 * n_load_ - 2 - done_; }
  double Pstar() const { return pmin_ * std::pow(factor_, rung()); }
  /// P* of the level before the current one.
  double previous_Pstar() const { return pmin_ * std::pow(factor_, done_ <= n_load_ ? done_ - 1 : 2 * n_load_ - 1 - done_); }

  void start_level(System& s, const Scales& sc) {
    impose(s, sc, sc.P_from_star(Pstar()));
    level_start_step_ = s.step;
    level_wall_ = 0.0;
    level_started_ = true;
    met_at_ = -1;
    if (done_ == 0 && ramp_steps_ > 0) {
      const Sym3 sig = s.stress();
      P_start_ = path_ == "isotropic" ? pressure(sig) : sig[axis_];
    }
    if (s.energy_budget()) s.reset_energy_budget();  // each row: the budget of its level
    wall0_ = level_wall_;
    pace_ = Pace();
  }
  void resume_level(System& s, const Scales& sc) {
    const long n = s.step - level_start_step_;
    impose(s, sc, n < ramp_steps_ ? ramp_P(sc, n + 1) : sc.P_from_star(Pstar()));
    ramping_ = n + 1 < ramp_steps_;
    wall0_ = level_wall_;
    pace_ = Pace();
  }

  /// The target P after k steps of the level's ramp (from the previous
  /// level's P, or the stage's measured one; this level's from k = ramp_steps).
  double ramp_P(const Scales& sc, long k) const {
    const double P1 = sc.P_from_star(Pstar());
    if (k >= ramp_steps_) return P1;
    const double P0 = done_ == 0 ? P_start_ : sc.P_from_star(previous_Pstar());
    return P0 + (P1 - P0) * (static_cast<double>(k) / static_cast<double>(ramp_steps_));
  }
  long long hold_end() const { return met_at_ + static_cast<long long>(std::ceil(hold_factor_ * met_at_)); }
  /// A check on the ramp (sets the target P of the next step) or in the hold
  /// (nothing to look at): true then, and the level goes on.
  bool in_ramp_or_hold(System& s, const Scales& sc) {
    const long n = s.step - level_start_step_;
    if (n < ramp_steps_) {
      impose(s, sc, ramp_P(sc, n + 1));
      ramping_ = n + 1 < ramp_steps_;
      residuals_text_ = "ramp " + num(n + 1) + "/" + num(ramp_steps_);
      return true;
    }
    if (met_at_ < 0 || n >= hold_end()) return false;
    residuals_text_ = hold_text(n);
    return true;
  }
  std::string hold_text(long n) const { return "hold " + num(n) + "/" + num(hold_end()) + " steps, e_met " + num(e_met_); }
  /// The criteria are met: with a hold, it begins (true: the level goes on).
  bool start_hold(const System& s) {
    if (!(hold_factor_ > 0) || met_at_ >= 0) return false;
    met_at_ = s.step - level_start_step_;
    e_met_ = 1.0 / s.solid_fraction() - 1.0;
    residuals_text_ = hold_text(met_at_);
    return met_at_ < hold_end();
  }

  void impose(System& s, const Scales& sc, double P) const {
    Cell& c = s.cell;
    for (int a = 0; a < 3; ++a) {
      if (path_ == "isotropic" || a == axis_) {
        c.control[a] = AxisControl::Stress;
        c.target_stress[a] = P;
      } else if (path_ == "oedometric") {
        c.control[a] = AxisControl::StrainRate;
        c.strain_rate[a] = 0.0;
        c.Ldot[a] = 0.0;
      } else {  // triaxial
        c.control[a] = AxisControl::Stress;
        c.target_stress[a] = sc.P_from_star(lateral_);
      }
    }
  }

  static EquilibriumResiduals residuals_without_rattlers(const System& s, const Scales& sc, int min_contacts) {
    const Backbone b = find_backbone(s, min_contacts);
    return residuals(s, sc, &b.rattler);
  }

  static bool cohesive(const System& s) {
    for (const LawSlot& l : s.laws())
      if (l.law->roles() & kRoleCohesion) return true;
    return false;
  }

  void write_row(TableOutput& t, const System& s, const Scales& sc, const Backbone& b) const {
    const int k = rung();
    const double Pstar = this->Pstar(), P = sc.P_from_star(Pstar);
    const double N = static_cast<double>(s.particles.size());
    const auto& c = s.counts();
    const double phi = s.solid_fraction();
    const std::vector<int> z = s.coordination();
    std::size_t rattlers = 0;
    for (int q : z) rattlers += q == 0;
    const Sym3 sig = s.stress();
    std::vector<std::string> row = {
        loading() ? "load" : "unload", num(k), num(Pstar), num(P), num(1.0 / phi - 1.0), num(phi),
        num(2.0 * (c.touching + c.distant) / N), num(2.0 * c.touching / N), num(2.0 * c.distant / N),
        num(rattlers / N), num(sc.kappa(P)), num(s.step - level_start_step_), num(s.time - stage_start_time_),
        num(level_wall_), num(sig[0]), num(sig[1]), num(sig[2]), num(s.cell.L[0]), num(s.cell.L[1]),
        num(s.cell.L[2]), num(s.dt), num(b.z_star()), num(b.rattler_fraction())};
    for (std::string& x : fabric_cells(measure_fabric(s))) row.push_back(std::move(x));
    if (hold_factor_ > 0) row.insert(row.end(), {num(met_at_), num(e_met_)});
    t.write_row(row);
  }

  double pmin_, pmax_, factor_;
  bool unload_;
  std::string path_;
  int axis_;
  double lateral_;
  long long check_every_, max_steps_;
  EquilibriumTolerances tol_;
  std::string kinetic_grains_;
  int min_contacts_;
  long long ramp_steps_;
  double hold_factor_;
  bool state_files_;
  std::string output_, forces_;
  int n_load_ = 0;
  // progress (checkpointed)
  bool started_ = false;
  int done_ = 0;  // levels equilibrated
  bool level_started_ = false;
  long level_start_step_ = 0;
  double level_wall_ = 0.0;
  double stage_start_time_ = 0.0;
  long steps_total_ = 0;
  std::vector<long> level_steps_;  // steps of each equilibrated level, for the ETA
  long long met_at_ = -1;          // hold: the level's steps when its criteria were met (-1: not yet)
  double e_met_ = 0.0;             // hold: e then
  double P_start_ = 0.0;           // ramp: the measured pressure when the first level began
  // derived in begin()
  int min_contacts_used_ = 0;
  bool skip_rattlers_ = false;
  bool ramping_ = false;  // the next step is on the level's ramp: check every step
  Pace pace_;         // of the level, in this process
  double wall0_ = 0;  // level_wall_ when pace_ started
  std::string residuals_text_;  // of the last check, for the progress line
};

}  // namespace

WETDEM_PROTOCOL("compress", "1.0",
                "stepwise stress-controlled compression/decompression, equilibrium at every level (paper 3.2)",
                kParams, Compress)
