// From a validated recipe to a System (see wetdem/io/run.hpp).
#include <cmath>
#include <fstream>
#include <sstream>

#include "wetdem/io/run.hpp"
#include "wetdem/random.hpp"

namespace wetdem::io {

namespace fs = std::filesystem;

namespace {

/// Reads a configuration CSV: a header naming the columns id,x,y,z,diameter
/// (any order; optional vx,vy,vz,wx,wy,wz), '#' comment lines, SI units.
void read_particles_csv(const fs::path& file, double density, const std::array<double, 3>& L, Particles& p) {
  std::ifstream in(file);
  if (!in) throw RecipeError("/particles/file", "cannot read " + file.string());
  std::string line;
  std::vector<std::string> cols;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) {
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
      while (!c.empty() && c.front() == ' ') c.erase(c.begin());
      cols.push_back(c);
    }
    break;
  }
  auto col = [&](const std::string& n) -> long {
    for (std::size_t k = 0; k < cols.size(); ++k)
      if (cols[k] == n) return static_cast<long>(k);
    return -1;
  };
  for (const char* need : {"x", "y", "z", "diameter"})
    if (col(need) < 0)
      throw RecipeError("/particles/file", file.string() + ": the header has no column '" + need +
                                               "' (expected id,x,y,z,diameter[,vx,vy,vz,wx,wy,wz])");
  const long cid = col("id"), cx = col("x"), cy = col("y"), cz = col("z"), cd = col("diameter");
  const long cv[6] = {col("vx"), col("vy"), col("vz"), col("wx"), col("wy"), col("wz")};
  std::vector<double> row;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    row.clear();
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) {
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      while (end && *end == ' ') ++end;
      if (end == c.c_str() || *end != '\0' || !std::isfinite(v))
        throw RecipeError("/particles/file", file.string() + ":" + std::to_string(lineno) +
                                                 ": not a finite number: '" + c + "'");
      row.push_back(v);
    }
    if (row.size() != cols.size())
      throw RecipeError("/particles/file", file.string() + ":" + std::to_string(lineno) + ": expected " +
                                               std::to_string(cols.size()) + " columns, got " +
                                               std::to_string(row.size()));
    const double d = row[cd];
    if (!(d > 0))
      throw RecipeError("/particles/file", file.string() + ":" + std::to_string(lineno) + ": diameter must be > 0");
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

}  // namespace

void build_system(const Recipe& r, System& s, int threads) {
  Particles& p = s.particles;
  p.resize(0);
  if (!r.particles.file.empty()) {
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
}

Scales make_scales(const Recipe& r, const System& s) {
  Scales sc;
  double mean_d = 0.0;
  for (double x : s.particles.radius) mean_d += 2.0 * x;
  mean_d /= static_cast<double>(std::max<std::size_t>(1, s.particles.size()));
  sc.a = std::isnan(r.scale_a) ? mean_d : r.scale_a;
  sc.rho = r.particles.density;
  sc.m_a = sc.rho * M_PI * sc.a * sc.a * sc.a / 6.0;
  auto from_laws = [&](const char* name) {
    for (const auto& l : r.law_objects)
      if (auto v = l->scale(name)) return *v;
    return double(NAN);
  };
  // F0 = π a γ cosθ (MODEL.md §1) from the capillary law's surface tension,
  // unless the recipe gives /scales/F0.
  const double gc = from_laws("gamma_cos_theta");
  sc.F0 = !std::isnan(r.scale_F0) ? r.scale_F0 : std::isfinite(gc) ? M_PI * sc.a * gc : from_laws("F0");
  sc.D_r = from_laws("D_r");
  sc.E = from_laws("E");
  sc.nu = from_laws("nu");
  sc.K_N = from_laws("K_N");
  return sc;
}

}  // namespace wetdem::io
