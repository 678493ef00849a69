// From a validated recipe to a System (see wetdem/run/run.hpp).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/csv.hpp"
#include "wetdem/run/run.hpp"
#include "wetdem/random.hpp"

namespace wetdem::io {

namespace fs = std::filesystem;

namespace {

/// Reads a configuration CSV: a header naming the columns id,x,y,z,diameter
/// (any order; optional vx,vy,vz,wx,wy,wz), '#' comment lines, SI units.
void read_particles_csv(const fs::path& file, double density, const std::array<double, 3>& L, Particles& p) {
  CsvData t;
  try {
    t = read_csv(file);
  } catch (const std::exception& e) {
    throw RecipeError("/particles/file", std::string("cannot read ") + e.what());
  }
  for (const char* need : {"x", "y", "z", "diameter"})
    if (t.column(need) < 0)
      throw RecipeError("/particles/file", file.string() + ": the header has no column '" + need +
                                               "' (expected id,x,y,z,diameter[,vx,vy,vz,wx,wy,wz])");
  const long cid = t.column("id"), cx = t.column("x"), cy = t.column("y"), cz = t.column("z"),
             cd = t.column("diameter");
  const long cv[6] = {t.column("vx"), t.column("vy"), t.column("vz"), t.column("wx"), t.column("wy"), t.column("wz")};
  std::vector<double> row;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string where = file.string() + ":" + std::to_string(t.lines[r]);
    row.clear();
    for (const std::string& c : t.rows[r]) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (end == c.c_str() || *end != '\0' || !std::isfinite(v))
        throw RecipeError("/particles/file", where + ": not a finite number: '" + c + "'");
      row.push_back(v);
    }
    if (row.size() != t.header.size())
      throw RecipeError("/particles/file", where + ": expected " + std::to_string(t.header.size()) +
                                               " columns, got " + std::to_string(row.size()));
    const double d = row[cd];
    if (!(d > 0)) throw RecipeError("/particles/file", where + ": diameter must be > 0");
    const std::int64_t gid = cid >= 0 ? static_cast<std::int64_t>(row[cid]) : static_cast<std::int64_t>(p.size());
    const std::size_t k = p.add(gid, 0.5 * d, density, row[cx] / L[0], row[cy] / L[1], row[cz] / L[2]);
    std::vector<double>* vel[6] = {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz};
    for (int q = 0; q < 6; ++q)
      if (cv[q] >= 0) (*vel[q])[k] = row[cv[q]];
  }
  if (p.size() == 0) throw RecipeError("/particles/file", file.string() + ": no grains");
}

double draw_diameter(const DiameterSpec& d, Rng& rng) {
  if (d.distribution == "mono") return d.value;
  if (d.distribution == "uniform") return d.min + (d.max - d.min) * rng.uniform();
  for (int tries = 0; tries < 1000000; ++tries) {  // lognormal, clipped to [min, max] by rejection
    const double x = d.median * std::exp(d.sigma * rng.normal());
    if (x >= d.min && x <= d.max) return x;
  }
  throw RecipeError("/particles/diameter", "the lognormal distribution has (almost) no weight in [min, max]");
}

/// /particles/from: the source's final state, then this recipe's cell settings.
void load_source_state(const Recipe& r, System& s) {
  const SourceRun& src = *r.particles.from;
  try {
    load_system(*src.checkpoint, s);
  } catch (const CheckpointError& e) {
    throw RecipeError("/particles/from", e.what());
  }
  const nlohmann::json& cell = src.recipe.value("cell", nlohmann::json::object());
  if (r.cell.mass_factor != cell.value("mass_factor", 1.0)) s.cell.mass = r.cell.mass_factor * s.total_mass();
  s.cell.viscosity = r.cell.viscosity;
  s.cell.max_strain_rate = r.cell.max_strain_rate;
}

}  // namespace

void build_system(const Recipe& r, System& s, int threads) {
  Particles& p = s.particles;
  p.resize(0);
  if (r.particles.from) {
    p.add(0, 0.5, r.particles.density, 0.0, 0.0, 0.0);  // replaced by the source's grains below
  } else if (!r.particles.file.empty()) {
    read_particles_csv(r.particles.file, r.particles.density, r.cell.L, p);
  } else {
    Rng rng(derive_seed(r.seed, "particles"));
    for (long long k = 0; k < r.particles.count; ++k)
      p.add(k, 0.5 * draw_diameter(r.particles.diameter, rng), r.particles.density, 0.0, 0.0, 0.0);
  }
  for (int a = 0; a < 3; ++a) s.cell.L[a] = std::isnan(r.cell.L[a]) ? 1.0 : r.cell.L[a];
  s.cell.set_fixed();
  s.cell.mass = r.cell.mass_factor * s.total_mass();
  s.cell.viscosity = r.cell.viscosity;
  s.cell.max_strain_rate = r.cell.max_strain_rate;

  std::vector<LawSlot> slots;
  for (std::size_t k = 0; k < r.laws.size(); ++k) slots.push_back({r.laws[k].name, r.law_objects[k], {}});
  s.set_laws(std::move(slots));
  if (r.output.energy_budget) s.set_energy_budget(true);

  double mean_d = 0.0;
  for (double x : p.radius) mean_d += 2.0 * x;
  mean_d /= static_cast<double>(p.size());
  const double a = std::isnan(r.scale_a) ? mean_d : r.scale_a;
  s.set_skin(r.skin_over_a * a);
  s.time_step = r.time_step;
  s.dt = r.time_step.dt > 0 ? r.time_step.dt : r.time_step.dt_max;
  s.max_overlap_fraction = r.max_overlap;
  s.sort_interval = r.sort_interval;
  s.threads = threads;
  s.forces_valid = false;
  if (r.particles.from) load_source_state(r, s);
}

GrainSummary summarize(const Particles& p) {
  GrainSummary g;
  g.count = static_cast<double>(p.size());
  for (double x : p.radius) {
    g.mean_d += 2.0 * x;
    g.volume += 4.0 / 3.0 * M_PI * x * x * x;
    g.r_max = std::max(g.r_max, x);
  }
  g.mean_d /= std::max(1.0, g.count);
  return g;
}

namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
/// P(lo < X < hi) for a standard normal X, accurate in both tails.
double normal_mass(double lo, double hi) {
  if (lo > 0) return 0.5 * (std::erfc(lo / std::sqrt(2.0)) - std::erfc(hi / std::sqrt(2.0)));
  return normal_cdf(hi) - normal_cdf(lo);
}

/// E[d^k] of the recipe's diameter distribution (the lognormal one clipped to [min, max]).
double diameter_moment(const DiameterSpec& d, int k) {
  if (d.distribution == "mono") return std::pow(d.value, k);
  if (d.distribution == "uniform") {
    if (!(d.max - d.min > 1e-12 * d.max)) return std::pow(0.5 * (d.min + d.max), k);
    return (std::pow(d.max, k + 1) - std::pow(d.min, k + 1)) / ((k + 1) * (d.max - d.min));
  }
  if (d.sigma == 0.0) return std::pow(d.median, k);
  const double s = d.sigma, lo = std::log(d.min / d.median) / s, hi = std::log(d.max / d.median) / s;
  return std::pow(d.median, k) * std::exp(0.5 * k * k * s * s) * normal_mass(lo - k * s, hi - k * s) /
         normal_mass(lo, hi);
}

}  // namespace

GrainSummary summarize(const Recipe& r) {
  const DiameterSpec& d = r.particles.diameter;
  if (d.distribution == "lognormal" && d.sigma > 0) {
    const double w = normal_mass(std::log(d.min / d.median) / d.sigma, std::log(d.max / d.median) / d.sigma);
    if (!(w > 1e-4))  // draw_diameter() rejects up to 1e6 draws per grain
      throw RecipeError("/particles/diameter", "the lognormal distribution has (almost) no weight in [min, max] (" +
                                                   fmt(w) + "): widen [min, max]");
  }
  GrainSummary g;
  g.count = static_cast<double>(r.particles.count);
  g.mean_d = diameter_moment(d, 1);
  g.volume = g.count * M_PI / 6.0 * diameter_moment(d, 3);
  g.r_max = 0.5 * (d.distribution == "mono" ? d.value : d.min);
  if (d.distribution == "lognormal" && d.sigma == 0.0) g.r_max = 0.5 * d.median;
  return g;
}

Scales make_scales(const Recipe& r, const System& s) { return make_scales(r, summarize(s.particles)); }

Scales make_scales(const Recipe& r, const GrainSummary& g) {
  return wetdem::make_scales(std::isnan(r.scale_a) ? g.mean_d : r.scale_a, r.particles.density, r.law_objects,
                             r.scale_F0);
}

namespace {

/// With a capillary law present, F0 = pi a gamma cos(theta) and
/// V* = sqrt(F0 D_r / m) (eq. 3) fail only by overflow or underflow: throws
/// naming the key that pushes the scale out of range the most, counted in
/// decades from the paper's reference case.
void explain_capillary_scales(const Recipe& r, const Scales& sc) {
  std::size_t cap = r.law_objects.size();
  for (std::size_t k = 0; k < r.law_objects.size() && cap == r.law_objects.size(); ++k)
    if (r.law_objects[k]->scales() & kScaleGammaCosTheta) cap = k;
  if (cap == r.law_objects.size() || !std::isnan(r.scale_F0)) return;
  const std::string law = r.laws[cap].pointer;
  const double gc = r.law_objects[cap]->scale(kScaleGammaCosTheta);
  const std::string a_key = !std::isnan(r.scale_a) ? "/scales/a" : r.particles.file.empty() ? "/particles/diameter"
                                                                                             : "/particles/file";
  struct Factor {
    std::string key;
    double decades;  // log10 of its effect on the scale, relative to the reference case
  };
  auto blame = [](std::vector<Factor> f, bool too_large) {
    std::sort(f.begin(), f.end(), [&](const Factor& x, const Factor& y) {
      return too_large ? x.decades > y.decades : x.decades < y.decades;
    });
    return f.front().key;
  };
  const double da = std::log10(sc.a / 1.1e-4), dg = std::log10(gc / 0.0727);
  if (!(std::isnormal(sc.F0) && sc.F0 > 0)) {
    const bool large = !(sc.F0 < 1.0);
    throw RecipeError(blame({{a_key, da}, {law + "/gamma", dg}}, large),
                      "the capillary force scale F0 = pi a gamma cos(theta) = " + fmt(sc.F0) + " N (a = " +
                          fmt(sc.a) + " m) is outside the range of floating-point numbers");
  }
  const double v = sc.V_star();
  if (std::isfinite(sc.D_r) && !(std::isnormal(v) && std::isnormal(v * v))) {
    const bool large = !(v < 1.0);
    // V*^2 = 6 gamma cos(theta) D_r / (rho a^2)
    throw RecipeError(blame({{law + "/gamma", dg},
                             {law + "/V_m", std::log10(sc.D_r / 1.1e-5)},
                             {"/particles/density", -std::log10(sc.rho / 2500.0)},
                             {a_key, -2.0 * da}},
                            large),
                      "the velocity scale V* = sqrt(F0 D_r / m) = " + fmt(v) + " m/s (eq. 3; F0 = " + fmt(sc.F0) +
                          " N, D_r = " + fmt(sc.D_r) + " m, m = " + fmt(sc.m_a) +
                          " kg) is outside the range of floating-point numbers");
  }
}

}  // namespace

void validate_recipe(const Recipe& r, const GrainSummary& g, const Scales& sc) {
  const bool drawn = r.particles.file.empty() && !r.particles.from;
  if (drawn) summarize(r);  // refuses a distribution with (almost) no weight, whether or not drawn yet
  const std::string diameter = drawn ? "/particles/diameter" : r.particles.from ? "/particles/from" : "/particles/file";
  // Grains whose size or mass is not a usable floating-point number.
  const double d3 = sc.a * sc.a * sc.a;
  if (!(std::isnormal(d3) && std::isnormal(g.volume)))
    throw RecipeError(std::isnan(r.scale_a) ? diameter : "/scales/a",
                      "a grain of diameter " + fmt(sc.a) + " m has a volume a^3 = " + fmt(d3) +
                          " m^3 outside the range of floating-point numbers");
  if (!(std::isnormal(sc.m_a) && std::isnormal(sc.m_a * g.count)))
    throw RecipeError("/particles/density", "the grain mass rho pi a^3/6 = " + fmt(sc.m_a) + " kg (a = " + fmt(sc.a) +
                                                " m) is outside the range of floating-point numbers");
  if (!std::isnormal(r.cell.mass_factor * sc.m_a * g.count))
    throw RecipeError("/cell/mass_factor", "the cell mass M_c = mass_factor x total grain mass = " +
                                               fmt(r.cell.mass_factor * sc.m_a * g.count) +
                                               " kg is outside the range of floating-point numbers");

  // The first cell against the neighbour cut-off (the minimum-image convention).
  double L = NAN;
  if (!std::isnan(r.cell.L[0])) {
    L = std::min({r.cell.L[0], r.cell.L[1], r.cell.L[2]});
  } else if (!r.protocols.empty() && r.protocol_objects.front()->creates_configuration() &&
             r.protocols.front().params.has("phi0")) {
    L = std::cbrt(g.volume / r.protocols.front().params.real("phi0"));  // a cube at solid fraction phi0
  }
  double range = 0.0;
  std::size_t widest = 0;
  for (const auto& laws : r.stage_law_objects)  // a stage's parameters may widen a law's range
    for (std::size_t k = 0; k < laws.size(); ++k)
      if (laws[k]->range() > range) {
        range = laws[k]->range();
        widest = k;
      }
  const double skin = r.skin_over_a * sc.a;
  const double list_range = r.time_step.dt > 0 ? range : std::max(range, 0.25 * skin);
  const double rc = 2.0 * g.r_max + list_range + skin;
  if (std::isfinite(L) && !(L > 2.0 * rc)) {
    std::string key = !std::isnan(r.cell.L[0]) ? "/cell/L" : drawn ? "/particles/count" : diameter;
    if (range >= 2.0 * g.r_max && range >= skin)  // the capillary law's range is V_m^(1/3)
      key = r.laws[widest].pointer + (r.laws[widest].params.has("V_m") ? "/V_m" : "");
    else if (skin >= 2.0 * g.r_max) key = "/neighbour/skin_over_a";
    throw RecipeError(key, "the neighbour cut-off 2 R_max + range + skin = " + fmt(rc) + " m (range " + fmt(range) +
                               " m, skin " + fmt(skin) + " m) is not less than half the first cell edge L = " +
                               fmt(L) + " m: the minimum-image convention fails; use more grains" +
                               (range > skin ? ", a shorter range (smaller V_m)" : "") + " or a smaller skin");
  }
  try {
    validate_stages(r, sc);
  } catch (const RecipeError&) {
    explain_capillary_scales(r, sc);  // a stage that needs F0 or V* while a capillary law is there
    throw;
  }
}

void check_recipe(const Recipe& r) {
  if (r.particles.file.empty() && !r.particles.from) {
    const GrainSummary g = summarize(r);
    validate_recipe(r, g, make_scales(r, g));
    return;
  }
  System s;  // the grains of /particles/file are read (and checked line by line), or the source's checkpoint
  build_system(r, s, 1);
  const GrainSummary g = summarize(s.particles);
  validate_recipe(r, g, make_scales(r, g));
}

}  // namespace wetdem::io
