// Recipe reading, validation and resolution (see wetdem/run/recipe.hpp).
#include "wetdem/run/recipe.hpp"

#include "wetdem/integrator.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/files.hpp"

namespace wetdem::io {

using nlohmann::json;
namespace fs = std::filesystem;

void apply_override(json& recipe, const std::string& assignment) {
  const auto eq = assignment.find('=');
  const std::string where = "--set " + assignment;
  if (eq == std::string::npos || eq == 0 || assignment[0] != '/')
    throw RecipeError("", where + ": expected /json/pointer=value, e.g. --set /contact_laws/0/mu=0.5");
  const std::string ptr = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (!valid_utf8(ptr)) throw RecipeError(ptr, "--set: the pointer is not valid UTF-8");
  if (!valid_utf8(text)) throw RecipeError(ptr, "--set: the value is not valid UTF-8");
  json value = json::parse(text, nullptr, false);
  if (value.is_discarded()) value = text;  // a bare word is a string
  json::json_pointer jp;
  try {
    jp = json::json_pointer(ptr);
  } catch (const json::exception& e) {
    throw RecipeError(ptr, "--set: not a valid JSON pointer");
  }
  // Walk the pointer: array indices must exist; missing objects are created
  // (an unknown key is then refused by the validation like any other).
  const json* node = &recipe;
  std::string walked;
  std::vector<std::string> tokens;
  for (json::json_pointer p = jp; !p.empty(); p = p.parent_pointer()) tokens.insert(tokens.begin(), p.back());
  for (std::size_t t = 0; t < tokens.size() && node; ++t) {
    const std::string& tok = tokens[t];
    const std::string array = walked.empty() ? "/" : walked;
    if (node->is_array()) {
      if (t + 1 == tokens.size() && tok == "-") break;  // appends
      if (tok.empty() || tok.find_first_not_of("0123456789") != std::string::npos)
        throw RecipeError(ptr, "--set: " + array + " is an array: '" + tok + "' is not an index");
      if (tok.size() > 1 && tok[0] == '0')
        throw RecipeError(ptr, "--set: array index '" + tok + "' has a leading zero (RFC 6901)");
      if (tok.size() > 18 || std::stoull(tok) >= node->size())
        throw RecipeError(ptr, "--set: index out of range of the array " + array + " (size " +
                                   std::to_string(node->size()) + ")");
      node = &(*node)[std::stoull(tok)];
    } else if (node->is_object()) {
      node = node->contains(tok) ? &(*node)[tok] : nullptr;
    } else {
      throw RecipeError(ptr, "--set: " + walked + " is not an object or an array");
    }
    walked += "/" + pointer_token(tok);
  }
  try {
    recipe[jp] = std::move(value);
  } catch (const json::exception& e) {
    throw RecipeError(ptr, std::string("--set: cannot set this pointer: ") + e.what());
  }
}

namespace {

// The kernel's own sections, declared as modules declare their parameters
// (ParamSpec): validated by check_params() and described by recipe_schema().
const ParamSpec kTopParams[] = {
    text_param("title", "", "free text, shown in run.json"),
    int_param("seed", 1, 0, 4611686018427387904.0, "seed of every random draw (grains, stages)"),
};
const ParamSpec kParticlesParams[] = {
    optional_int_param("count", 1, 100000000, "number of grains drawn (or give file)"),
    real_param("density", "kg/m^3", 2500.0, 0.0, kUnbounded, "grain density", true),
    text_param("file", "", "CSV of the grains: id,x,y,z,diameter[,vx,vy,vz,wx,wy,wz] (needs /cell/L)"),
};
const ParamSpec kDiameterParams[] = {
    choice_param("distribution", "uniform|lognormal|mono", "law of the diameters"),
    optional_real_param("value", "m", 0.0, kUnbounded, "mono: the diameter", true),
    optional_real_param("min", "m", 0.0, kUnbounded, "uniform: smallest; lognormal: clip (0.2 median)", true),
    optional_real_param("max", "m", 0.0, kUnbounded, "uniform: largest; lognormal: clip (5 median)", true),
    optional_real_param("median", "m", 0.0, kUnbounded, "lognormal: median diameter", true),
    optional_real_param("sigma", "1", 0.0, 2.0, "lognormal: standard deviation of ln d"),
};
const ParamSpec kCellParams[] = {
    real_param("mass_factor", "1", 1.0, 0.0, kUnbounded, "stress controller: M_c = factor x total grain mass", true),
    real_param("viscosity", "kg/s", 0.0, 0.0, kUnbounded, "cell damping force -eta_c dL/dt"),
    real_param("max_strain_rate", "1/s", 0.0, 0.0, kUnbounded, "bound on |dL/dt|/L (0 = none)"),
};
// Velocity Verlet with the near-critical normal dashpot (ζ = 0.98, at
// half-step velocities) is stable for ω dt < 2(sqrt(1+ζ²) − ζ) ≈ 0.84, and a
// tangential spring with rotations is ~1.7× faster than the normal mode:
// fraction ≤ 0.5 keeps every composition stable.
const ParamSpec kTimeStepParams[] = {
    optional_real_param("dt", "s", 0.0, kUnbounded, "fixed time step (or fraction and dt_max)", true),
    optional_real_param("fraction", "1", 0.0, 0.5, "automatic: dt = fraction sqrt(m*/k), default 0.1", true),
    optional_real_param("dt_max", "s", 0.0, kUnbounded, "automatic: upper bound of dt (required)", true),
};
const ParamSpec kNeighbourParams[] = {
    real_param("skin_over_a", "1", 0.2, 0.0, 10.0, "Verlet skin in units of the reference diameter", true),
    int_param("sort_interval", 20, 0, 1000000, "list rebuilds between spatial re-sorts of the grains (0 = never)"),
};
const ParamSpec kLimitsParams[] = {
    real_param("max_overlap", "1", 0.25, 0.0, 1.0, "a deflection above this fraction of the smaller radius stops",
               true),
};
const ParamSpec kScalesParams[] = {
    optional_real_param("a", "m", 0.0, kUnbounded, "reference diameter (default: mean diameter)", true),
    optional_real_param("F0", "N", 0.0, kUnbounded, "force scale (default: pi a gamma cos(theta))", true),
};
const ParamSpec kOutputParams[] = {
    real_param("checkpoint_minutes", "min", 5.0, 0.0, kUnbounded, "wall time between checkpoints"),
    real_param("progress_seconds", "s", 2.0, 0.0, kUnbounded, "wall time between progress lines"),
    bool_param("vtk", true, "ParaView files of every equilibrated state"),
    bool_param("xyz", true, "OVITO (extended XYZ) files of every equilibrated state"),
    bool_param("lammps", false, "LAMMPS dump custom (grains) and dump local (contacts, menisci) files of every state"),
    bool_param("plots", true, "PNG plots at the end of the run (gnuplot)"),
    bool_param("energy_budget", false,
               "the energy budget (work, kinetic, stored, dissipated by mechanism) at the end of the stages' tables"),
};

template <std::size_t N>
ParamValues check(json& j, const std::string& pointer, const ParamSpec (&specs)[N],
                  const std::vector<std::string>& reserved = {}) {
  return check_params(j, pointer, specs, N, reserved);
}

/// The object at `key` of `parent` (created empty when absent).
json& section(json& parent, const std::string& pointer, const std::string& key) {
  json& v = parent[key];
  Section(v, pointer + "/" + pointer_token(key));  // refuses what is not an object, naming its type
  return v;
}

const std::vector<std::string> kTopKeys = {"particles", "cell",   "contact_laws", "integrator", "time_step",
                                           "neighbour", "limits", "protocol",     "output",     "scales",
                                           "modules",   "wetdem"};

void parse_particles(json& j, Recipe& r) {
  auto& P = r.particles;
  const ParamValues v = check(j, "/particles", kParticlesParams, {"diameter", "from"});
  P.density = v.real("density");
  if (r.particles.from) {
    for (const char* k : {"count", "diameter", "file"})
      if (j.contains(k) && !(j[k].is_string() && j[k].get<std::string>().empty()))
        throw RecipeError(std::string("/particles/") + k,
                          "conflicts with /particles/from: the grains come from the checkpoint of " +
                              r.particles.from->folder.string());
    const json& src = r.particles.from->recipe.at("particles");  // checked by load_source()
    const double rho = src.at("density").get<double>();
    if (P.density != rho)
      throw RecipeError("/particles/density", "conflicts with /particles/from: the grains of " +
                                                  r.particles.from->folder.string() + " have the density " + fmt(rho) +
                                                  " kg/m^3 (leave it out)");
    return;
  }
  const std::string& file = v.text("file");
  if (!file.empty()) {
    P.file = fs::path(file).is_absolute() ? fs::path(file) : fs::absolute(r.base_dir / file);
    if (!fs::exists(P.file)) throw RecipeError("/particles/file", "no such file: " + P.file.string());
    j["file"] = P.file.lexically_normal().string();
    if (j.contains("count") || j.contains("diameter"))
      throw RecipeError("/particles", "give either \"file\" or \"count\" and \"diameter\", not both");
    return;
  }
  if (!j.contains("count")) throw RecipeError("/particles/count", "required (number of grains), or give \"file\"");
  P.count = v.integer("count");
  if (!j.contains("diameter"))
    throw RecipeError("/particles/diameter", "required (m): a number, or {\"distribution\": ...}");
  json& d = j["diameter"];
  if (d.is_number()) {
    P.diameter.distribution = "mono";
    P.diameter.value = d.get<double>();
    if (!(P.diameter.value > 0) || !std::isfinite(P.diameter.value))
      throw RecipeError("/particles/diameter", "must be > 0 m, got " + fmt(P.diameter.value));
    return;
  }
  const std::string ptr = "/particles/diameter";
  const ParamValues dv = check(d, ptr, kDiameterParams);
  auto& D = P.diameter;
  D.distribution = dv.text("distribution");
  const std::vector<std::string> keys = D.distribution == "mono"      ? std::vector<std::string>{"value"}
                                        : D.distribution == "uniform" ? std::vector<std::string>{"min", "max"}
                                                                      : std::vector<std::string>{"median", "sigma", "min", "max"};
  for (const char* k : {"value", "min", "max", "median", "sigma"}) {
    if (!d.contains(k) || std::find(keys.begin(), keys.end(), k) != keys.end()) continue;
    std::string list = "distribution";
    for (const auto& a : keys) list += ", " + a;
    throw RecipeError(ptr + "/" + k, "unknown key for the \"" + D.distribution + "\" distribution (allowed here: " +
                                         list + ")");
  }
  const auto required = [&](const char* k, const char* unit) {
    if (!d.contains(k)) throw RecipeError(ptr + "/" + k, std::string("required (") + unit + ")");
    return dv.real(k);
  };
  if (D.distribution == "mono") {
    D.value = required("value", "m");
  } else if (D.distribution == "uniform") {
    D.min = required("min", "m");
    D.max = required("max", "m");
    if (!(D.max >= D.min)) throw RecipeError(ptr + "/max", "must be >= " + fmt(D.min) + " m, got " + fmt(D.max));
  } else {
    D.median = required("median", "m");
    D.sigma = required("sigma", "1");
    D.min = d.contains("min") ? dv.real("min") : 0.2 * D.median;
    D.max = d.contains("max") ? dv.real("max") : 5.0 * D.median;
    if (!(D.min <= D.median)) throw RecipeError(ptr + "/min", "must be <= " + fmt(D.median) + " m, got " + fmt(D.min));
    if (!(D.max >= D.median)) throw RecipeError(ptr + "/max", "must be >= " + fmt(D.median) + " m, got " + fmt(D.max));
    if (!(D.max > D.min))
      throw RecipeError(ptr + "/max", "must be > min for a lognormal distribution (use a number for equal grains)");
    d["min"] = D.min;
    d["max"] = D.max;
  }
}

void check_source(SourceRun& s, json& j);

/// /particles/from: reads the source folder's run.json and final checkpoint,
/// and fills in the sections of `j` it does not give from the source's.
std::shared_ptr<const SourceRun> load_source(json& j, const fs::path& base_dir) {
  if (!j.contains("particles") || !j["particles"].is_object() || !j["particles"].contains("from")) return nullptr;
  const std::string ptr = "/particles/from";
  const json& f = j["particles"]["from"];
  if (!f.is_string() || f.get<std::string>().empty()) throw RecipeError(ptr, "must be a run folder (string)");
  auto src = std::make_shared<SourceRun>();
  const fs::path given = f.get<std::string>();
  src->folder = (given.is_absolute() ? given : fs::absolute(base_dir / given)).lexically_normal();
  const std::string dir = src->folder.string();
  std::error_code ec;
  if (!fs::is_directory(src->folder, ec)) throw RecipeError(ptr, "no such run folder: " + dir);
  const fs::path rj = src->folder / "run.json", ck = src->folder / "checkpoint.bin";
  if (!fs::is_regular_file(rj, ec)) throw RecipeError(ptr, dir + " has no run.json: not a wetdem run folder");
  try {
    src->recipe = parse_json_text(read_file(rj), rj.string());
  } catch (const std::exception& e) {
    throw RecipeError(ptr, e.what());
  }
  if (!src->recipe.is_object() || !src->recipe.contains("protocol") || !src->recipe["protocol"].is_array())
    throw RecipeError(ptr, rj.string() + " holds no resolved recipe");
  if (!fs::is_regular_file(ck, ec))
    throw RecipeError(ptr, dir + " has no checkpoint.bin: the run never reached a checkpoint");
  try {
    src->checkpoint = std::make_shared<const CheckpointReader>(ck);
    src->meta = src->checkpoint->get_json("meta");
  } catch (const CheckpointError& e) {
    throw RecipeError(ptr, e.what());
  }
  try {
    check_source(*src, j);
  } catch (const json::exception& e) {
    throw RecipeError(ptr, rj.string() + " or its checkpoint's meta is malformed: " + e.what());
  }
  return src;
}

void check_source(SourceRun& s, json& j) {
  const std::string ptr = "/particles/from", dir = s.folder.string(), rj = (s.folder / "run.json").string();
  const json& m = s.meta;
  const std::size_t stages = s.recipe["protocol"].size();
  if (!m.is_object() || m.value("run_format", 0) != kRunFormat)
    throw RecipeError(ptr, s.checkpoint->where() + "run format " +
                               (m.is_object() ? m.value("run_format", json(1)).dump() : "?") + ", this wetdem reads " +
                               std::to_string(kRunFormat) + " only: run the source recipe again with this wetdem");
  if (m.value("recipe", std::string()) != recipe_identity(s.recipe))
    throw RecipeError(ptr, s.checkpoint->where() + "written by another recipe than " + rj +
                               " holds (was run.json edited?)");
  if (!m.contains("stage") || !m["stage"].is_number_unsigned() || m["stage"].get<std::size_t>() != stages)
    throw RecipeError(ptr, dir + " has not finished (its checkpoint is in stage " +
                               (m.contains("stage") ? m["stage"].dump() : "?") + " of " + std::to_string(stages) +
                               "): finish it first (wetdem run --resume " + dir + ")");
  const json w = s.recipe.value("wetdem", json::object());
  s.stage_offset = stages + w.value("from", json::object()).value("stage_offset", std::size_t{0});
  // What this recipe leaves out is the source's: the same laws, time step, ...
  for (const char* k : {"modules", "contact_laws", "integrator", "time_step", "neighbour", "limits", "scales"})
    if (!j.contains(k) && s.recipe.contains(k)) j[k] = s.recipe[k];
  if (!j.contains("cell") && s.recipe.contains("cell")) {
    j["cell"] = s.recipe["cell"];
    if (j["cell"].is_object()) j["cell"].erase("L");  // the cell's shape is the checkpoint's
  }
  // The reference diameter of the source (its mean diameter, summed in the
  // order the grains were drawn), so that the reduced units are the same.
  if (!j.contains("scales")) j["scales"] = json::object();
  json& sc = j["scales"];
  if (sc.is_object() && !sc.contains("a")) {
    const json a = w.value("scales", json::object()).value("a", json());
    if (a.is_number()) sc["a"] = a;
  }
  const json& sp = s.recipe.at("particles");
  if (!sp.is_object() || !sp.contains("density") || !sp["density"].is_number())
    throw RecipeError(ptr, rj + " has no /particles/density: not a resolved recipe");
  json& p = j["particles"];
  p["from"] = dir;
  if (!p.contains("density")) p["density"] = sp["density"];
}

void parse_cell(json& j, Recipe& r) {
  const ParamValues v = check(j, "/cell", kCellParams, {"L"});
  if (j.contains("L") && r.particles.from)
    throw RecipeError("/cell/L", "conflicts with /particles/from: the cell is the checkpoint's of " +
                                     r.particles.from->folder.string());
  if (j.contains("L")) {
    const json& L = j["L"];
    if (!L.is_array() || L.size() != 3)
      throw RecipeError("/cell/L", "must be an array of three edge lengths in m, e.g. [0.002, 0.002, 0.002]");
    for (int a = 0; a < 3; ++a) {
      if (!L[a].is_number() || !(L[a].get<double>() > 0))
        throw RecipeError("/cell/L/" + std::to_string(a), "must be a number > 0 (m)");
      r.cell.L[a] = L[a].get<double>();
    }
  }
  r.cell.mass_factor = v.real("mass_factor");
  r.cell.viscosity = v.real("viscosity");
  r.cell.max_strain_rate = v.real("max_strain_rate");
}

ModuleUse resolve_module(json& j, const std::string& ptr, const std::string& selector, ModuleKind kind,
                         ModuleLoader& loader, const fs::path& base_dir, const std::string& reserved = "") {
  if (!j.is_object()) throw RecipeError(ptr, "must be an object like {\"" + selector + "\": \"name\", ...}");
  if (!j.contains(selector) || !j[selector].is_string())
    throw RecipeError(ptr + "/" + selector, std::string("required: the name of a ") + to_string(kind) + " module");
  ModuleUse u;
  u.name = j[selector].get<std::string>();
  u.pointer = ptr;
  try {
    if (j.contains("module_file")) {
      if (!j["module_file"].is_string()) throw RecipeError(ptr + "/module_file", "must be a path (string)");
      fs::path f = j["module_file"].get<std::string>();
      if (f.is_relative()) {
        f = fs::absolute(base_dir / f);
        j["module_file"] = f.string();  // resolved recipes carry absolute paths (run.json resumes from elsewhere)
      }
      u.info = loader.open(f);
      if (u.info.descriptor->kind != kind || u.name != u.info.descriptor->name)
        throw RecipeError(ptr + "/module_file", u.info.file.string() + " is " + to_string(u.info.descriptor->kind) +
                                                    " '" + u.info.descriptor->name + "', not " + to_string(kind) +
                                                    " '" + u.name + "'");
    } else {
      u.info = loader.find(kind, u.name);
    }
  } catch (const ModuleError& e) {
    throw RecipeError(ptr + "/" + selector, e.what());
  }
  const ModuleDescriptor& d = *u.info.descriptor;
  std::vector<std::string> keys = {selector, "module_file"};
  if (!reserved.empty()) keys.push_back(reserved);
  u.params = check_params(j, ptr, d.params, d.n_params, keys);
  return u;
}

template <class T, class F>
std::shared_ptr<T> create(const ModuleUse& u, F factory) {
  try {
    return std::shared_ptr<T>(factory(u.params));
  } catch (const ParamError& e) {
    throw RecipeError(u.pointer + (e.key().empty() ? "" : "/" + e.key()), e.what());
  } catch (const std::invalid_argument& e) {
    throw RecipeError(u.pointer, e.what());
  }
}

/// A stage's /protocol/k/contact_laws, {"<law>": {"<parameter>": value, ...}}:
/// the parameters some laws take during that stage.  Returns the laws in force
/// in the stage.  `laws` is the resolved /contact_laws.
std::vector<std::shared_ptr<const ContactLaw>> stage_laws(json& stage, const std::string& ptr, const json& laws,
                                                         const Recipe& r) {
  std::vector<std::shared_ptr<const ContactLaw>> out = r.law_objects;
  if (!stage.contains("contact_laws")) return out;
  const std::string op = ptr + "/contact_laws";
  json& o = stage["contact_laws"];
  if (!o.is_object())
    throw RecipeError(op, "must be an object like {\"viscous\": {\"zeta_roll\": 1e-6}}: the parameters some "
                          "laws of /contact_laws take during this stage");
  std::string names;
  for (const ModuleUse& u : r.laws) names += (names.empty() ? "" : ", ") + u.name;
  for (auto it = o.begin(); it != o.end(); ++it) {
    const std::string lp = op + "/" + pointer_token(it.key());
    std::vector<std::size_t> at;
    for (std::size_t k = 0; k < r.laws.size(); ++k)
      if (r.laws[k].name == it.key()) at.push_back(k);
    if (at.empty()) throw RecipeError(lp, "no law '" + it.key() + "' in /contact_laws [" + names + "]");
    if (at.size() > 1)
      throw RecipeError(lp, "/contact_laws has " + std::to_string(at.size()) + " laws '" + it.key() +
                                "': a stage cannot say which one it changes");
    if (!it.value().is_object() || it.value().empty())
      throw RecipeError(lp, "must be an object of the law's parameters in this stage, e.g. {\"zeta_roll\": 1e-6}");
    json merged = laws[at[0]];
    for (auto p = it.value().begin(); p != it.value().end(); ++p) {
      if (p.key() == "law" || p.key() == "module_file")
        throw RecipeError(lp + "/" + pointer_token(p.key()),
                          "a stage changes a law's parameters, not the law: give the law in /contact_laws");
      merged[p.key()] = p.value();
    }
    ModuleUse u = r.laws[at[0]];
    u.pointer = lp;  // errors name the stage's keys (the others were checked at /contact_laws)
    u.params = check_params(merged, lp, u.info.descriptor->params, u.info.descriptor->n_params, {"law", "module_file"});
    out[at[0]] = create<const ContactLaw>(u, u.info.descriptor->create_contact_law);
    try {
      check_law_replacement(u.name, *r.law_objects[at[0]], *out[at[0]]);
    } catch (const std::invalid_argument& e) {
      throw RecipeError(lp, e.what());
    }
  }
  return out;
}

}  // namespace

Recipe parse_recipe(json j, const fs::path& base_dir, const std::vector<std::string>& overrides) {
  if (!j.is_object()) throw RecipeError("", "a recipe is a JSON object");
  check_json_bounds(j);
  for (const auto& o : overrides) apply_override(j, o);
  if (!overrides.empty()) check_json_bounds(j);
  Recipe r;
  r.base_dir = base_dir;
  {
    const ParamValues top = check(j, "", kTopParams, kTopKeys);  // unknown top-level keys: the most common typo
    r.title = top.text("title");
    r.seed = j["seed"].get<std::uint64_t>();  // exact (a ParamValue is a double)
  }
  if (j.contains("wetdem") && !j["wetdem"].is_object())  // run.json's provenance block: informational
    throw RecipeError("/wetdem", "must be an object (written by wetdem in run.json)");

  r.particles.from = load_source(j, base_dir);  // before the sections it fills in

  {  // modules: the search path comes first, everything else needs it
    json& mj = section(j, "", "modules");
    if (!mj.contains("paths")) mj["paths"] = json::array();
    Section m(mj, "/modules");
    json* paths = m.raw("paths");
    if (!paths->is_array()) throw RecipeError("/modules/paths", "must be an array of folders");
    for (std::size_t k = 0; k < paths->size(); ++k) {
      if (!(*paths)[k].is_string()) throw RecipeError("/modules/paths/" + std::to_string(k), "must be a string");
      fs::path p = (*paths)[k].get<std::string>();
      r.module_paths.push_back(p.is_absolute() ? p : fs::absolute(base_dir / p));
      std::error_code ec;
      if (!fs::is_directory(r.module_paths.back(), ec))
        throw RecipeError("/modules/paths/" + std::to_string(k),
                          (fs::exists(r.module_paths.back(), ec) ? "not a folder: " : "no such folder: ") +
                              r.module_paths.back().string());
      (*paths)[k] = r.module_paths.back().string();  // resolved recipes carry absolute paths
    }
    m.done();
  }
  r.loader = std::make_shared<ModuleLoader>(ModuleLoader::default_search_path(r.module_paths));

  parse_particles(section(j, "", "particles"), r);
  parse_cell(section(j, "", "cell"), r);

  {  // contact laws
    json* laws = j.contains("contact_laws") ? &j["contact_laws"] : nullptr;
    if (!laws) throw RecipeError("/contact_laws", "required: the ordered list of contact laws");
    if (!laws->is_array()) throw RecipeError("/contact_laws", "must be an array of {\"law\": name, ...parameters}");
    std::vector<LawSlot> slots;
    for (std::size_t k = 0; k < laws->size(); ++k) {
      const std::string ptr = "/contact_laws/" + std::to_string(k);
      ModuleUse u = resolve_module((*laws)[k], ptr, "law", ModuleKind::ContactLaw, *r.loader, base_dir);
      auto law = create<const ContactLaw>(u, u.info.descriptor->create_contact_law);
      slots.push_back({u.name, law, {}});
      r.laws.push_back(std::move(u));
      r.law_objects.push_back(law);
    }
    try {
      check_composition(slots);
    } catch (const std::invalid_argument& e) {
      throw RecipeError("/contact_laws", e.what());
    }
    if (r.particles.from) {  // the contacts' history is that of the source's laws
      json src = r.particles.from->recipe.value("contact_laws", json::array());
      if (!src.is_array()) src = json::array();
      const auto law_of = [&](std::size_t k) {
        return k < src.size() && src[k].is_object() && src[k].contains("law") && src[k]["law"].is_string()
                   ? src[k]["law"].get<std::string>()
                   : std::string("?");
      };
      std::string names;
      for (std::size_t k = 0; k < src.size(); ++k) names += (k ? ", " : "") + law_of(k);
      for (std::size_t k = 0; k < std::max(src.size(), r.laws.size()); ++k) {
        const std::string name = law_of(k);
        if (k < r.laws.size() && k < src.size() && r.laws[k].name == name) continue;
        throw RecipeError(k < r.laws.size() ? "/contact_laws/" + std::to_string(k) + "/law" : "/contact_laws",
                          "the run of /particles/from (" + r.particles.from->folder.string() + ") has the laws [" +
                              names + "]: the contacts' history continues with the same laws in the same order "
                              "(their parameters may change)");
      }
    }
  }

  {  // integrator
    json& ij = section(j, "", "integrator");
    if (!ij.contains("name")) ij["name"] = "velocity_verlet";
    r.integrator = resolve_module(ij, "/integrator", "name", ModuleKind::Integrator, *r.loader, base_dir);
    create<Integrator>(r.integrator, r.integrator.info.descriptor->create_integrator);  // its own checks, now
  }

  {  // time step
    json& tj = section(j, "", "time_step");
    const ParamValues t = check(tj, "/time_step", kTimeStepParams);
    r.time_step.dt = t.real("dt");
    if (std::isnan(r.time_step.dt)) {
      r.time_step.dt = 0.0;
      r.time_step.fraction = tj.contains("fraction") ? t.real("fraction") : 0.1;
      tj["fraction"] = r.time_step.fraction;
      if (!tj.contains("dt_max")) throw RecipeError("/time_step/dt_max", "required (s)");
      r.time_step.dt_max = t.real("dt_max");
    } else if (tj.contains("fraction") || tj.contains("dt_max")) {
      throw RecipeError("/time_step", "give either \"dt\" (fixed) or \"fraction\" and \"dt_max\" (automatic)");
    }
  }

  {  // neighbour search and limits
    const ParamValues n = check(section(j, "", "neighbour"), "/neighbour", kNeighbourParams);
    r.skin_over_a = n.real("skin_over_a");
    r.sort_interval = static_cast<int>(n.integer("sort_interval"));
    r.max_overlap = check(section(j, "", "limits"), "/limits", kLimitsParams).real("max_overlap");
  }

  {  // scales
    const ParamValues s = check(section(j, "", "scales"), "/scales", kScalesParams);
    r.scale_a = s.real("a");
    r.scale_F0 = s.real("F0");
  }

  {  // protocol sequence
    json* prot = j.contains("protocol") ? &j["protocol"] : nullptr;
    if (!prot || !prot->is_array() || prot->empty())
      throw RecipeError("/protocol", "required: a non-empty array of stages like {\"protocol\": \"dynamics\", ...}");
    for (std::size_t k = 0; k < prot->size(); ++k) {
      const std::string ptr = "/protocol/" + std::to_string(k);
      ModuleUse u =
          resolve_module((*prot)[k], ptr, "protocol", ModuleKind::Protocol, *r.loader, base_dir, "contact_laws");
      r.protocol_objects.push_back(create<Protocol>(u, u.info.descriptor->create_protocol));
      r.protocols.push_back(std::move(u));
      r.stage_law_objects.push_back(stage_laws((*prot)[k], ptr, j["contact_laws"], r));
    }
    const bool has_positions = !r.particles.file.empty() || r.particles.from;
    if (!has_positions && !r.protocol_objects.front()->creates_configuration())
      throw RecipeError("/protocol/0", "the grains have no positions yet: start with a preparation protocol (e.g. "
                                       "\"prepare_gas\") or give /particles/file");
    if (!r.particles.file.empty()) {
      for (int a = 0; a < 3; ++a)
        if (std::isnan(r.cell.L[a]))
          throw RecipeError("/cell/L", "required when the positions come from /particles/file");
    }
  }

  {  // outputs
    const ParamValues o = check(section(j, "", "output"), "/output", kOutputParams);
    r.output.checkpoint_minutes = o.real("checkpoint_minutes");
    r.output.progress_seconds = o.real("progress_seconds");
    r.output.vtk = o.flag("vtk");
    r.output.xyz = o.flag("xyz");
    r.output.lammps = o.flag("lammps");
    r.output.plots = o.flag("plots");
    r.output.energy_budget = o.flag("energy_budget");
  }
  r.resolved = std::move(j);
  return r;
}

namespace {

/// The JSON Schema of one parameter.
json param_schema(const ParamSpec& p) {
  json s;
  std::string text = p.description ? p.description : "";
  if (p.unit && *p.unit && std::string(p.unit) != "1") text += " (" + std::string(p.unit) + ")";
  s["description"] = text;
  switch (p.type) {
    case ParamType::Real:
    case ParamType::Integer:
      s["type"] = p.type == ParamType::Real ? "number" : "integer";
      if (std::isfinite(p.min)) s[p.min_exclusive ? "exclusiveMinimum" : "minimum"] = p.min;
      if (std::isfinite(p.max)) s["maximum"] = p.max;
      if (!p.optional && !std::isnan(p.default_value)) s["default"] = p.default_value;
      break;
    case ParamType::Bool:
      s["type"] = "boolean";
      s["default"] = p.default_value != 0.0;
      break;
    case ParamType::Choice: {
      json e = json::array();
      std::stringstream ss(p.choices);
      for (std::string item; std::getline(ss, item, '|');) e.push_back(item);
      s["enum"] = e;
      s["default"] = e.front();
      break;
    }
    case ParamType::Text:
      s["type"] = "string";
      s["default"] = p.choices ? p.choices : "";
      break;
  }
  return s;
}

/// An object of these parameters (plus `extra` properties); no other key.
json object_schema(const ParamSpec* specs, std::size_t n, json extra = json::object(), const char* title = nullptr) {
  json s = {{"type", "object"}, {"additionalProperties", false}};
  if (title) s["description"] = title;
  json props = std::move(extra);
  json required = json::array();
  for (std::size_t k = 0; k < n; ++k) {
    props[specs[k].name] = param_schema(specs[k]);
    if (!specs[k].optional && specs[k].type != ParamType::Choice && specs[k].type != ParamType::Text &&
        specs[k].type != ParamType::Bool && std::isnan(specs[k].default_value))
      required.push_back(specs[k].name);
  }
  s["properties"] = std::move(props);
  if (!required.empty()) s["required"] = std::move(required);
  return s;
}
template <std::size_t N>
json table_schema(const ParamSpec (&specs)[N], json extra = json::object(), const char* title = nullptr) {
  return object_schema(specs, N, std::move(extra), title);
}

/// One of the modules of `kind`, told apart by the value of `selector`.
json modules_schema(const std::vector<const ModuleDescriptor*>& modules, ModuleKind kind, const std::string& selector,
                    const json& extra = json::object()) {
  json one_of = json::array();
  for (const ModuleDescriptor* d : modules) {
    if (d->kind != kind) continue;
    json props = {{selector, {{"const", d->name}}},
                  {"module_file", {{"type", "string"}, {"description", "load the module from this file"}}}};
    props.update(extra);
    json m = object_schema(d->params, d->n_params, props, d->summary);
    json req = m.contains("required") ? m["required"] : json::array();
    req.push_back(selector);
    m["required"] = req;
    m["title"] = d->name;
    one_of.push_back(std::move(m));
  }
  return {{"oneOf", one_of}};
}

}  // namespace

json recipe_schema(ModuleLoader& loader) {
  std::vector<const ModuleDescriptor*> modules;
  std::set<std::pair<int, std::string>> seen;  // the first found of a kind and name is the one used
  for (const auto& m : loader.discover())
    if (m.descriptor && seen.insert({static_cast<int>(m.descriptor->kind), m.descriptor->name}).second)
      modules.push_back(m.descriptor);
  const json positive = {{"type", "number"}, {"exclusiveMinimum", 0}};
  json diameter = {{"description", "grain diameter (m): a number, or a distribution"},
                   {"oneOf", {positive, table_schema(kDiameterParams)}}};
  json cell_L = {{"description", "cell edges (m)"}, {"type", "array"}, {"items", positive},
                 {"minItems", 3}, {"maxItems", 3}};
  json paths = {{"type", "object"},
                {"additionalProperties", false},
                {"properties",
                 {{"paths", {{"type", "array"}, {"items", {{"type", "string"}}}, {"description", "extra module folders"}}}}}};
  json props = {
      {"particles", table_schema(kParticlesParams,
                                 {{"diameter", diameter},
                                  {"from", {{"type", "string"},
                                            {"description", "run folder whose final state (grains, cell, contacts "
                                                            "with their history) this run continues"}}}},
                                 "the grains")},
      {"cell", table_schema(kCellParams, {{"L", cell_L}}, "the periodic cell and its stress controller")},
      {"contact_laws", {{"description", "the contact laws, composed in this order"},
                        {"type", "array"},
                        {"items", modules_schema(modules, ModuleKind::ContactLaw, "law")}}},
      {"integrator", modules_schema(modules, ModuleKind::Integrator, "name")},
      {"time_step", table_schema(kTimeStepParams, json::object(), "fixed dt, or automatic: fraction and dt_max")},
      {"neighbour", table_schema(kNeighbourParams, json::object(), "the Verlet list")},
      {"limits", table_schema(kLimitsParams, json::object(), "blow-up detection")},
      {"protocol", {{"description", "the stages, run in this order"},
                    {"type", "array"},
                    {"minItems", 1},
                    {"items", modules_schema(modules, ModuleKind::Protocol, "protocol",
                                             {{"contact_laws",
                                               {{"type", "object"},
                                                {"description", "the parameters some laws of /contact_laws take "
                                                                "during this stage: {\"<law>\": {\"<parameter>\": "
                                                                "value}}"},
                                                {"additionalProperties", {{"type", "object"}, {"minProperties", 1}}}}}})}}},
      {"output", table_schema(kOutputParams, json::object(), "what a run writes")},
      {"scales", table_schema(kScalesParams, json::object(), "reference scales of the reduced units")},
      {"modules", paths},
      {"wetdem", {{"type", "object"}, {"description", "provenance, written by wetdem in run.json"}}},
  };
  json schema = table_schema(kTopParams, std::move(props), "a wetdem recipe (README.md)");
  schema["required"] = {"contact_laws", "protocol"};
  schema["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  schema["title"] = "wetdem recipe";
  return schema;
}

Recipe load_recipe(const fs::path& file, const std::vector<std::string>& overrides) {
  std::error_code ec;
  const auto bytes = fs::file_size(file, ec);
  if (!ec && bytes > kMaxRecipeBytes)
    throw RecipeError("", "recipe " + file.string() + " is " + std::to_string(bytes) +
                              " bytes, more than a recipe may hold (" + std::to_string(kMaxRecipeBytes) + ")");
  std::ifstream in(file);
  if (!in || fs::is_directory(file, ec)) throw RecipeError("", "cannot read recipe " + file.string());
  std::ostringstream text;
  text << in.rdbuf();
  json j = parse_json_text(text.str(), "recipe " + file.string());
  if (!j.is_object()) throw RecipeError("", "recipe " + file.string() + " is not a JSON object {...}");
  Recipe r = parse_recipe(std::move(j), file.parent_path().empty() ? fs::path(".") : file.parent_path(), overrides);
  r.file = file;
  return r;
}

}  // namespace wetdem::io
