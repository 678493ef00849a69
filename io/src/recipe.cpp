// Recipe reading, validation and resolution (see wetdem/io/recipe.hpp).
#include "wetdem/io/recipe.hpp"

#include <fstream>
#include <sstream>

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

const std::vector<std::string> kTopKeys = {"title",  "seed",      "particles", "cell",   "contact_laws",
                                           "integrator", "time_step", "neighbour", "limits", "protocol",
                                           "output", "scales",    "modules",   "wetdem"};

void parse_particles(Section s, Recipe& r) {
  auto& P = r.particles;
  P.density = s.real("density", 2500.0, 0.0, kUnbounded, "kg/m^3", true);
  const std::string file = s.text("file", "");
  if (!file.empty()) {
    P.file = fs::path(file).is_absolute() ? fs::path(file) : fs::absolute(r.base_dir / file);
    if (!fs::exists(P.file)) throw RecipeError(s.at("file"), "no such file: " + P.file.string());
    s.node()["file"] = P.file.lexically_normal().string();
    if (s.has("count") || s.has("diameter"))
      throw RecipeError(s.pointer(), "give either \"file\" or \"count\" and \"diameter\", not both");
    s.declare("count");
    s.declare("diameter");
    s.done();
    return;
  }
  if (!s.has("count")) throw RecipeError(s.at("count"), "required (number of grains), or give \"file\"");
  P.count = s.integer("count", 0, 1, 100000000);
  json* d = s.raw("diameter");
  if (!d) throw RecipeError(s.at("diameter"), "required (m): a number, or {\"distribution\": ...}");
  if (d->is_number()) {
    P.diameter.distribution = "mono";
    P.diameter.value = d->get<double>();
    if (!(P.diameter.value > 0) || !std::isfinite(P.diameter.value))
      throw RecipeError(s.at("diameter"), "must be > 0 m, got " + fmt(P.diameter.value));
  } else {
    Section ds(*d, s.at("diameter"));
    P.diameter.distribution = ds.choice("distribution", {"uniform", "lognormal", "mono"});
    if (P.diameter.distribution == "mono") {
      P.diameter.value = ds.real("value", NAN, 0.0, kUnbounded, "m", true);
    } else if (P.diameter.distribution == "uniform") {
      P.diameter.min = ds.real("min", NAN, 0.0, kUnbounded, "m", true);
      P.diameter.max = ds.real("max", NAN, P.diameter.min, kUnbounded, "m");
    } else {
      P.diameter.median = ds.real("median", NAN, 0.0, kUnbounded, "m", true);
      P.diameter.sigma = ds.real("sigma", NAN, 0.0, 2.0, "1");
      P.diameter.min = ds.real("min", 0.2 * P.diameter.median, 0.0, P.diameter.median, "m", true);
      P.diameter.max = ds.real("max", 5.0 * P.diameter.median, P.diameter.median, kUnbounded, "m");
      if (!(P.diameter.max > P.diameter.min))
        throw RecipeError(ds.at("max"), "must be > min for a lognormal distribution (use a number for equal grains)");
    }
    ds.done();
  }
  s.declare("file");
  s.done();
}

void parse_cell(Section s, Recipe& r) {
  if (json* L = s.raw("L")) {
    if (!L->is_array() || L->size() != 3)
      throw RecipeError(s.at("L"), "must be an array of three edge lengths in m, e.g. [0.002, 0.002, 0.002]");
    for (int a = 0; a < 3; ++a) {
      if (!(*L)[a].is_number() || !((*L)[a].get<double>() > 0))
        throw RecipeError(s.at("L") + "/" + std::to_string(a), "must be a number > 0 (m)");
      r.cell.L[a] = (*L)[a].get<double>();
    }
  }
  r.cell.mass_factor = s.real("mass_factor", 1.0, 0.0, kUnbounded, "1", true);
  r.cell.viscosity = s.real("viscosity", 0.0, 0.0, kUnbounded, "kg/s");
  r.cell.max_strain_rate = s.real("max_strain_rate", 0.0, 0.0, kUnbounded, "1/s");
  s.done();
}

ModuleUse resolve_module(json& j, const std::string& ptr, const std::string& selector, ModuleKind kind,
                         ModuleLoader& loader, const fs::path& base_dir) {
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
  u.params = check_params(j, ptr, d.params, d.n_params, {selector, "module_file"});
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

}  // namespace

Recipe parse_recipe(json j, const fs::path& base_dir, const std::vector<std::string>& overrides) {
  if (!j.is_object()) throw RecipeError("", "a recipe is a JSON object");
  check_json_bounds(j);
  for (const auto& o : overrides) apply_override(j, o);
  if (!overrides.empty()) check_json_bounds(j);
  Recipe r;
  r.base_dir = base_dir;
  Section top(j, "");
  for (const auto& k : kTopKeys) top.declare(k);
  top.done();  // unknown top-level keys first: the most common typo

  if (json* meta = top.raw("wetdem"))  // run.json's provenance block: informational
    if (!meta->is_object()) throw RecipeError("/wetdem", "must be an object (written by wetdem in run.json)");
  r.title = top.text("title", "");
  r.seed = static_cast<std::uint64_t>(top.integer("seed", 1, 0, (1LL << 62)));

  {  // modules: the search path comes first, everything else needs it
    json& mj = top.object("modules");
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

  parse_particles(Section(top.object("particles"), "/particles"), r);
  parse_cell(Section(top.object("cell"), "/cell"), r);

  {  // contact laws
    json* laws = top.raw("contact_laws");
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
  }

  {  // integrator
    json& ij = top.object("integrator");
    if (!ij.contains("name")) ij["name"] = "velocity_verlet";
    r.integrator = resolve_module(ij, "/integrator", "name", ModuleKind::Integrator, *r.loader, base_dir);
  }

  {  // time step
    Section t(top.object("time_step"), "/time_step");
    r.time_step.dt = t.optional_real("dt", 0.0, kUnbounded, "s", true);
    if (std::isnan(r.time_step.dt)) {
      r.time_step.dt = 0.0;
      // Velocity Verlet with the near-critical normal dashpot (ζ = 0.98, at
      // half-step velocities) is stable for ω dt < 2(sqrt(1+ζ²) − ζ) ≈ 0.84,
      // and a tangential spring with rotations is ~1.7× faster than the
      // normal mode: fraction ≤ 0.5 keeps every composition stable.
      r.time_step.fraction = t.real("fraction", 0.1, 0.0, 0.5, "1", true);
      r.time_step.dt_max = t.real("dt_max", NAN, 0.0, kUnbounded, "s", true);
    } else {
      if (t.has("fraction") || t.has("dt_max"))
        throw RecipeError("/time_step", "give either \"dt\" (fixed) or \"fraction\" and \"dt_max\" (automatic)");
    }
    t.done();
  }

  {  // neighbour search and limits
    Section n(top.object("neighbour"), "/neighbour");
    r.skin_over_a = n.real("skin_over_a", 0.2, 0.0, 10.0, "1", true);
    r.sort_interval = static_cast<int>(n.integer("sort_interval", 20, 0, 1000000));
    n.done();
    Section l(top.object("limits"), "/limits");
    r.max_overlap = l.real("max_overlap", 0.25, 0.0, 1.0, "1", true);
    l.done();
  }

  {  // scales
    Section s(top.object("scales"), "/scales");
    r.scale_a = s.optional_real("a", 0.0, kUnbounded, "m", true);
    r.scale_F0 = s.optional_real("F0", 0.0, kUnbounded, "N", true);
    s.done();
  }

  {  // protocol sequence
    json* prot = top.raw("protocol");
    if (!prot || !prot->is_array() || prot->empty())
      throw RecipeError("/protocol", "required: a non-empty array of stages like {\"protocol\": \"dynamics\", ...}");
    for (std::size_t k = 0; k < prot->size(); ++k) {
      const std::string ptr = "/protocol/" + std::to_string(k);
      ModuleUse u = resolve_module((*prot)[k], ptr, "protocol", ModuleKind::Protocol, *r.loader, base_dir);
      r.protocol_objects.push_back(create<Protocol>(u, u.info.descriptor->create_protocol));
      r.protocols.push_back(std::move(u));
    }
    const bool has_positions = !r.particles.file.empty();
    if (!has_positions && !r.protocol_objects.front()->creates_configuration())
      throw RecipeError("/protocol/0", "the grains have no positions yet: start with a preparation protocol (e.g. "
                                       "\"prepare_gas\") or give /particles/file");
    if (has_positions) {
      for (int a = 0; a < 3; ++a)
        if (std::isnan(r.cell.L[a]))
          throw RecipeError("/cell/L", "required when the positions come from /particles/file");
    }
  }

  {  // outputs
    Section o(top.object("output"), "/output");
    r.output.checkpoint_minutes = o.real("checkpoint_minutes", 5.0, 0.0, kUnbounded, "min");
    r.output.progress_seconds = o.real("progress_seconds", 2.0, 0.0, kUnbounded, "s");
    r.output.vtk = o.flag("vtk", true);
    r.output.xyz = o.flag("xyz", true);
    r.output.plots = o.flag("plots", true);
    o.done();
  }
  r.resolved = std::move(j);
  return r;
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
