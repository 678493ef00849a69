// `dynamics` — integrate for a number of steps or a duration, at fixed cell
// or under stress control, writing a time series.
//
// Table DIR/<output> (default dynamics.csv), one row every `every` steps:
//   step,time,dt,kinetic_energy,sigma_xx,sigma_yy,sigma_zz,sigma_yz,sigma_xz,
//   sigma_xy,pressure,contacts,distant,phi,L1,L2,L3,rebuilds
// and, with /output/energy_budget, the budget since the stage's start
// (docs/energy.md): W_ext,K_trans,...,E_residual
// (stress of eq. 4, compression positive; contacts = pairs with h > 0,
// distant = pairs held by a meniscus at D > 0).
#include <cmath>

#include "support/support.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;
using namespace wetdem::protocols;

const ParamSpec kParams[] = {
    int_param("steps", 0, 0, 1e15, "number of time steps (or give duration)"),
    real_param("duration", "s", 0.0, 0.0, kUnbounded, "simulated time to run (or give steps)"),
    int_param("every", 100, 1, 1e12, "time-series row every this many steps"),
    choice_param("control", "fixed|pressure|keep",
                 "cell: fixed edges, isotropic stress control at P, or keep the previous stage's control"),
    real_param("P", "Pa", 0.0, 0.0, kUnbounded, "imposed pressure when control = pressure"),
    text_param("output", "dynamics.csv", "time-series file in the output folder"),
    bool_param("state_file", false, "write a state file (VTK/OVITO) at the end"),
};

class Dynamics final : public Protocol {
 public:
  explicit Dynamics(const ParamValues& p)
      : steps_(p.integer("steps")),
        duration_(p.real("duration")),
        every_(p.integer("every")),
        control_(p.text("control")),
        P_(p.real("P")),
        output_(p.text("output")),
        state_file_(p.flag("state_file")) {
    if ((steps_ > 0) == (duration_ > 0)) throw ParamError("steps", "give exactly one of steps > 0 or duration > 0");
    if (control_ == "pressure" && !(P_ > 0)) throw ParamError("P", "must be > 0 Pa when control = pressure");
  }

  std::vector<TableSpec> tables() const override {
    return {{output_,
             {"step", "time", "dt", "kinetic_energy", "sigma_xx", "sigma_yy", "sigma_zz", "sigma_yz", "sigma_xz",
              "sigma_xy", "pressure", "contacts", "distant", "phi", "L1", "L2", "L3", "rebuilds"},
             true}};
  }

  void begin(RunContext& ctx) override {
    System& s = ctx.system();
    if (started_) return;
    if (control_ == "fixed") s.cell.set_fixed();
    if (control_ == "pressure") s.cell.set_isotropic_pressure(P_);
    start_step_ = s.step;
    start_time_ = s.time;
    started_ = true;
  }
  bool done(const System& s) const override {
    if (steps_ > 0) return s.step - start_step_ >= steps_;
    return s.time - start_time_ >= duration_;
  }
  // A check every step: a row every `every` steps.
  Verdict check(RunContext& ctx) override {
    System& s = ctx.system();
    if (s.step == start_step_ && s.energy_budget()) s.reset_energy_budget();  // the budget of the stage
    if ((s.step - start_step_) % every_ == 0) row(ctx.table(output_), s);
    return Verdict::Continue;
  }
  StageProgress progress(const System& s) const override {
    const double left = steps_ > 0 ? double(start_step_ + steps_ - s.step)
                                   : (start_time_ + duration_ - s.time) / std::max(s.dt, 1e-300);
    return {"dynamics: step " + num(s.step - start_step_) + ", t = " + num(s.time) +
                " s, E_kin = " + num(s.kinetic_energy()) + " J",
            left};
  }
  void end(RunContext& ctx) override {
    const System& s = ctx.system();
    row(ctx.table(output_), s);  // the last step (no check runs there)
    if (state_file_) ctx.write_state("dynamics_" + num(s.step), double(s.step));
    ctx.log("dynamics: " + num(s.step - start_step_) + " steps, t = " + num(s.time) + " s");
  }

  StateRecord save_state() const override {
    StateRecord r;
    r.set_flag("started", started_);
    r.set_integer("start_step", start_step_);
    r.set_real("start_time", start_time_);
    return r;
  }
  void load_state(const StateRecord& r) override {
    started_ = r.flag("started");
    start_step_ = r.integer("start_step");
    start_time_ = r.real("start_time");
  }

 private:
  void row(TableOutput& t, const System& s) const {
    const Sym3 sig = s.stress();
    const auto& c = s.counts();
    t.write_row({num(s.step), num(s.time), num(s.dt), num(s.kinetic_energy()), num(sig[0]), num(sig[1]), num(sig[2]),
                 num(sig[3]), num(sig[4]), num(sig[5]), num(pressure(sig)), num(c.touching), num(c.distant),
                 num(s.solid_fraction()), num(s.cell.L[0]), num(s.cell.L[1]), num(s.cell.L[2]),
                 num(s.neighbours.rebuilds())});
  }

  long long steps_;
  double duration_;
  long long every_;
  std::string control_;
  double P_;
  std::string output_;
  bool state_file_;
  // progress (checkpointed)
  bool started_ = false;
  long start_step_ = 0;
  double start_time_ = 0.0;
};

}  // namespace

WETDEM_PROTOCOL("dynamics", "1.0", "integrate for a number of steps or a duration, writing a time series", kParams,
                Dynamics)
