// _wetdem: the native part of the Python package `wetdem` (python/wetdem).
//
// Recipe: load_recipe / parse_recipe with the CLI's --set overrides and
// checks.  Run: io::Run with its table rows and log lines routed to Python.
// Grains / Contacts: read-only numpy views, without copy, of the System's
// columns, valid until the run continues (epoch check on every access).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <signal.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wetdem/contact_batch.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/files.hpp"
#include "wetdem/run/recipe.hpp"
#include "wetdem/run/run.hpp"
#include "wetdem/module_loader.hpp"
#include "wetdem/version.hpp"

namespace py = pybind11;
using namespace wetdem;

namespace {

PyObject* g_error = nullptr;       // wetdem.Error
PyObject* g_recipe_error = nullptr;
PyObject* g_module_error = nullptr;
PyObject* g_checkpoint_error = nullptr;
PyObject* g_folder_in_use = nullptr;
PyObject* g_simulation_error = nullptr;
PyObject* g_stale_view = nullptr;

[[noreturn]] void raise(PyObject* type, const std::string& msg) {
  PyErr_SetString(type, msg.c_str());
  throw py::error_already_set();
}

void raise_recipe_error(const std::string& msg, const std::string& pointer) {
  py::object inst = py::reinterpret_borrow<py::object>(g_recipe_error)(msg);
  inst.attr("pointer") = pointer;
  PyErr_SetObject(g_recipe_error, inst.ptr());
}

nlohmann::json to_json(const py::handle& value) {
  const std::string text = py::module_::import("json").attr("dumps")(value, py::arg("allow_nan") = false).cast<std::string>();
  return nlohmann::json::parse(text);
}

py::object from_json(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

/// A recipe as the CLI sees it: a file (or a JSON value) plus --set overrides.
struct PyRecipe {
  std::filesystem::path file;  // empty: from a value
  nlohmann::json value;        // when from a value
  std::filesystem::path base_dir;
  std::vector<std::string> overrides;
  io::Recipe loaded;

  /// The CLI's validation: load_recipe (what `run` and `check` parse) and
  /// check_recipe (what `run` refuses before it starts).
  io::Recipe resolve(const std::vector<std::string>& ovr) const {
    io::Recipe r = file.empty() ? io::parse_recipe(value, base_dir, ovr) : io::load_recipe(file, ovr);
    io::check_recipe(r);
    return r;
  }
};

std::string assignment(const std::string& pointer, const py::handle& value) {
  if (pointer.empty() || pointer[0] != '/')
    throw io::RecipeError(pointer, "a JSON pointer starts with '/' (e.g. /particles/count)");
  return pointer + "=" + to_json(value).dump();
}

py::object cell_value(const std::string& s) {
  if (s.empty()) return py::str(s);
  char* end = nullptr;
  const long long i = std::strtoll(s.c_str(), &end, 10);
  if (*end == '\0') return py::int_(i);
  const double d = std::strtod(s.c_str(), &end);
  if (*end == '\0') return py::float_(d);
  return py::str(s);
}

/// Python's and wetdem's handlers of SIGINT and SIGTERM: Python's outside
/// run(), wetdem's (a checkpoint, then a stop) inside.
struct Handlers {
  struct sigaction sint{}, sterm{};
  void save() {
    sigaction(SIGINT, nullptr, &sint);
    sigaction(SIGTERM, nullptr, &sterm);
  }
  void install() const {
    sigaction(SIGINT, &sint, nullptr);
    sigaction(SIGTERM, &sterm, nullptr);
  }
};

struct PyRun {
  std::unique_ptr<io::Run> run;
  py::object callback;  // callable(table, row) or None
  long epoch = 0;       // bumped whenever C++ may change the system
  bool running = false;  // the system moves (false in a callback)
  bool active = false;   // inside run(), stage() or step() (a callback included)
  bool moved = false;    // a call returned normally since the run was built
  bool clean = true;     // the last call returned normally: the run stands between two steps
  Handlers python, wetdem;

  io::Run::Options options(int threads, bool overwrite) {
    if (threads < 1 || threads > 1024) throw io::RecipeError("", "threads must be between 1 and 1024");
    io::Run::Options o;
    o.threads = threads;
    o.overwrite = overwrite;
    py::list argv = py::module_::import("sys").attr("argv");
    o.command = "python3";
    for (auto a : argv) o.command += " " + py::str(a).cast<std::string>();
    o.on_log = [](const std::string& line, bool progress) {
      py::gil_scoped_acquire gil;
      py::object log = py::module_::import("logging").attr("getLogger")("wetdem");
      log.attr(progress ? "debug" : "info")(line);
    };
    o.on_row = [this](const std::string& table, const std::vector<std::string>& header,
                      const std::vector<std::string>& cells) {
      py::gil_scoped_acquire gil;
      if (callback.is_none()) return;
      py::dict row;
      for (std::size_t k = 0; k < cells.size(); ++k)
        row[py::str(k < header.size() ? header[k] : std::to_string(k))] = cell_value(cells[k]);
      running = false;  // the system holds still while the callback runs
      struct Resume {
        PyRun* r;
        ~Resume() {
          ++r->epoch;
          r->running = true;
        }
      } resume{this};
      callback(table, row);
    };
    return o;
  }
  /// Builds the run with Python's signal handlers kept outside run().
  template <class F>
  void build(F make) {
    python.save();
    {
      py::gil_scoped_release nogil;
      run = make();
    }
    wetdem.save();
    python.install();
  }
  /// One call into the run (run, stage, step), with the GIL released and
  /// wetdem's signal handlers in place; a stop on request (status 3) becomes
  /// KeyboardInterrupt, after which the run may go on.
  template <class F>
  void drive(F f) {
    if (active) raise(g_error, "the run is already running (a callback cannot drive it)");
    io::Run& r = get();
    active = running = true;
    clean = false;
    ++epoch;
    int status = 0;
    wetdem.install();
    try {
      py::gil_scoped_release nogil;
      status = f(r);
    } catch (...) {
      python.install();
      active = running = false;
      ++epoch;
      throw;
    }
    python.install();
    active = running = false;
    clean = moved = true;  // between two steps (a stop is at a safe point too)
    ++epoch;
    if (status == 3) {
      r.clear_stop_request();
      PyErr_SetString(PyExc_KeyboardInterrupt,
                      ("wetdem: stopped on request after a checkpoint; continue with wetdem.Run.resume('" +
                       r.output_dir().string() + "')")
                          .c_str());
      throw py::error_already_set();
    }
  }
  bool execute() {
    drive([](io::Run& r) { return r.execute(); });
    return get().done();
  }
  bool stage() {
    drive([](io::Run& r) { return r.stage(); });
    return get().done();
  }
  long long step(long long n) {
    if (n < 1) throw py::value_error("run.step(n): n must be >= 1, got " + std::to_string(n));
    const std::int64_t before = system().step;
    drive([n](io::Run& r) { return r.step(n); });
    return static_cast<long long>(system().step - before);
  }
  io::Run& get() const {
    if (!run) raise(g_error, "this run is closed");
    return *run;
  }
  const System& system() const { return get().system(); }
  /// Ends the run's hold on its folder (the lock) and its memory; a run
  /// stepped to a point between two steps is checkpointed there first.
  void close() {
    if (active) raise(g_error, "the run is running");
    if (run && moved && clean && !run->done()) {
      py::gil_scoped_release nogil;
      run->write_checkpoint();
    }
    ++epoch;
    run.reset();
  }
};

template <class T>
py::array view_of(const std::vector<T>& v, py::handle base) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))},
              v.data(), base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// A view of one state of a run's System.
struct View {
  PyRun* owner;
  py::object keep;  // the Run, alive while the view is
  long epoch;
  long step;
  const char* what;
  const System& check() const {
    if (owner->running || owner->epoch != epoch || !owner->run)
      raise(g_stale_view, std::string("this view of the ") + what + " at step " + std::to_string(step) +
                              " is stale: the run has moved on since (grains are re-sorted and the contact store "
                              "rebuilt as it runs); take a new one (run." + what + "())");
    return owner->system();
  }
};
struct GrainsView : View {};
struct ContactsView : View {};

template <class V>
V make_view(py::object run, const char* what) {
  PyRun& r = run.cast<PyRun&>();
  if (r.running) raise(g_error, "the run is running: views are taken in a callback or between calls (run(), stage(), step())");
  V v;
  v.owner = &r;
  v.keep = run;
  v.epoch = r.epoch;
  v.step = r.system().step;
  v.what = what;
  return v;
}

template <class V, class T>
void column(py::class_<V>& c, const char* name, std::vector<T> Particles::*member, const char* doc) {
  c.def_property_readonly(
      name, [member](py::object self) { return view_of(self.cast<V&>().check().particles.*member, self); }, doc);
}
template <class V, class T>
void pair_column(py::class_<V>& c, const char* name, std::vector<T> ContactStore::*member, const char* doc) {
  c.def_property_readonly(
      name, [member](py::object self) { return view_of(self.cast<V&>().check().contacts.*member, self); }, doc);
}

std::uintptr_t address_of(const System& s, const std::string& name) {
  const Particles& p = s.particles;
  const ContactStore& c = s.contacts;
  if (name == "sx") return reinterpret_cast<std::uintptr_t>(p.sx.data());
  if (name == "vx") return reinterpret_cast<std::uintptr_t>(p.vx.data());
  if (name == "radius") return reinterpret_cast<std::uintptr_t>(p.radius.data());
  if (name == "id") return reinterpret_cast<std::uintptr_t>(p.id.data());
  if (name == "i") return reinterpret_cast<std::uintptr_t>(c.i.data());
  if (name == "fn") return reinterpret_cast<std::uintptr_t>(c.fn.data());
  throw std::invalid_argument("no column " + name);
}

/// Unit vectors from i to j of every pair of the store (copy).
py::array_t<double> normals(const System& s) {
  const Particles& p = s.particles;
  const ContactStore& c = s.contacts;
  py::array_t<double> out({static_cast<py::ssize_t>(c.size()), py::ssize_t(3)});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t q = 0; q < c.size(); ++q) {
    const std::uint32_t a = c.i[q], b = c.j[q];
    const double d[3] = {s.cell.L[0] * (p.sx[b] + c.shx[q] - p.sx[a]), s.cell.L[1] * (p.sy[b] + c.shy[q] - p.sy[a]),
                         s.cell.L[2] * (p.sz[b] + c.shz[q] - p.sz[a])};
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int k = 0; k < 3; ++k) o(q, k) = r > 0 ? d[k] / r : 0.0;
  }
  return out;
}

py::array_t<bool> flag_mask(const System& s, std::uint8_t all, std::uint8_t any) {
  const ContactStore& c = s.contacts;
  py::array_t<bool> out(static_cast<py::ssize_t>(c.size()));
  auto o = out.mutable_unchecked<1>();
  for (std::size_t q = 0; q < c.size(); ++q) {
    const std::uint8_t f = q < c.state.size() ? c.state[q] : 0;  // no evaluation yet: no flags
    o(q) = (f & all) == all && (any == 0 || (f & any));
  }
  return out;
}

py::list list_modules(const std::vector<std::string>& paths) {
  std::vector<std::filesystem::path> extra(paths.begin(), paths.end());
  ModuleLoader loader(ModuleLoader::default_search_path(extra));
  py::list out;
  for (const auto& m : loader.discover()) {
    py::dict d;
    d["file"] = m.file.string();
    d["error"] = m.error;
    if (!m.descriptor) {
      out.append(d);
      continue;
    }
    const ModuleDescriptor& md = *m.descriptor;
    d["kind"] = to_string(md.kind);
    d["name"] = md.name;
    d["version"] = md.version;
    d["abi"] = md.abi_version;
    d["summary"] = md.summary;
    py::list params;
    for (std::size_t k = 0; k < md.n_params; ++k) {
      const ParamSpec& p = md.params[k];
      py::dict q;
      q["name"] = p.name;
      q["unit"] = p.unit ? p.unit : "";
      q["description"] = p.description;
      switch (p.type) {
        case ParamType::Real:
        case ParamType::Integer:
          q["type"] = p.type == ParamType::Real ? "real" : "integer";
          q["default"] = std::isnan(p.default_value) ? py::object(py::none()) : py::object(py::float_(p.default_value));
          q["required"] = std::isnan(p.default_value);
          q["min"] = p.min;
          q["max"] = p.max;
          q["min_exclusive"] = p.min_exclusive;
          break;
        case ParamType::Bool:
          q["type"] = "bool";
          q["default"] = p.default_value != 0;
          break;
        case ParamType::Choice: {
          q["type"] = "choice";
          py::list ch;
          std::string s = p.choices;
          for (std::size_t a = 0, b; a <= s.size(); a = b + 1) {
            b = s.find('|', a);
            if (b == std::string::npos) b = s.size();
            ch.append(s.substr(a, b - a));
          }
          q["choices"] = ch;
          q["default"] = ch.size() ? ch[0] : py::object(py::none());
          break;
        }
        case ParamType::Text:
          q["type"] = "text";
          q["default"] = p.choices;
          break;
      }
      params.append(q);
    }
    d["params"] = params;
    out.append(d);
  }
  return out;
}

PyObject* new_exception(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string full = std::string("wetdem.") + name;
  PyObject* e = PyErr_NewExceptionWithDoc(full.c_str(), doc, bases, nullptr);
  if (!e) throw py::error_already_set();
  m.add_object(name, py::handle(e));
  return e;
}

}  // namespace

PYBIND11_MODULE(_wetdem, m) {
  m.doc() = "native part of the wetdem package (see python/wetdem/__init__.py)";
  m.attr("__version__") = WETDEM_VERSION;
  m.attr("git_revision") = WETDEM_GIT_REVISION;

  g_error = new_exception(m, "Error", PyExc_Exception, "Base of wetdem's errors.");
  auto pair = [](PyObject* a, PyObject* b) { return PyTuple_Pack(2, a, b); };
  g_recipe_error = new_exception(m, "RecipeError", pair(g_error, PyExc_ValueError),
                                 "Bad input, refused as `wetdem run` refuses it; .pointer is the JSON pointer "
                                 "of the offending key ('' when the error is not about one key).");
  g_module_error = new_exception(m, "ModuleError", pair(g_error, PyExc_ValueError), "A module not found or refused.");
  g_checkpoint_error = new_exception(m, "CheckpointError", pair(g_error, PyExc_ValueError),
                                     "A run folder that cannot be resumed.");
  g_folder_in_use = new_exception(m, "FolderInUse", g_error, "Another process writes this run folder.");
  g_simulation_error = new_exception(m, "SimulationError", pair(g_error, PyExc_RuntimeError),
                                     "The simulation failed (a blow-up); the folder keeps what was written.");
  g_stale_view = new_exception(m, "StaleViewError", pair(g_error, PyExc_RuntimeError),
                               "A view of grains or contacts used after the run moved on.");

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::RecipeError& e) {
      raise_recipe_error(e.what(), e.pointer());
    } catch (const ModuleError& e) {
      PyErr_SetString(g_module_error, e.what());
    } catch (const io::CheckpointError& e) {
      PyErr_SetString(g_checkpoint_error, e.what());
    } catch (const io::FolderInUse& e) {
      PyErr_SetString(g_folder_in_use, e.what());
    } catch (const SimulationError& e) {
      PyErr_SetString(g_simulation_error, e.what());
    }
  });

  py::class_<PyRecipe>(m, "Recipe", "A recipe with its --set overrides, validated as the CLI validates it.")
      .def_static(
          "load",
          [](const std::string& path, const std::vector<std::string>& set) {
            PyRecipe r;
            r.file = path;
            r.overrides = set;
            r.loaded = r.resolve(r.overrides);
            return r;
          },
          py::arg("path"), py::arg("set") = std::vector<std::string>{},
          "Reads a recipe file; `set`: '/json/pointer=value' strings, as --set.")
      .def_static(
          "from_dict",
          [](py::handle value, const std::string& base_dir) {
            PyRecipe r;
            r.value = to_json(value);
            r.base_dir = std::filesystem::absolute(base_dir);
            r.loaded = r.resolve(r.overrides);
            return r;
          },
          py::arg("recipe"), py::arg("base_dir") = ".", "A recipe from a dict; relative paths from base_dir.")
      .def(
          "set",
          [](PyRecipe& r, const std::string& pointer, py::handle value) -> PyRecipe& {
            std::vector<std::string> ovr = r.overrides;
            ovr.push_back(assignment(pointer, value));
            r.loaded = r.resolve(ovr);
            r.overrides = std::move(ovr);
            return r;
          },
          py::arg("pointer"), py::arg("value"), py::return_value_policy::reference_internal,
          "Overrides one value by its JSON pointer, as --set; raises RecipeError naming the pointer.")
      .def_property_readonly("resolved", [](const PyRecipe& r) { return from_json(r.loaded.resolved); },
                             "The complete recipe, defaults filled in (what run.json records).")
      .def_property_readonly("overrides", [](const PyRecipe& r) { return r.overrides; })
      .def_property_readonly("file", [](const PyRecipe& r) { return r.file.string(); })
      .def("__repr__", [](const PyRecipe& r) {
        return "<wetdem.Recipe " + (r.file.empty() ? std::string("(dict)") : r.file.string()) + " with " +
               std::to_string(r.overrides.size()) + " overrides>";
      });

  py::class_<GrainsView> grains(m, "Grains",
                                "Read-only views (no copy) of the grains' columns at one state; stale, with "
                                "StaleViewError, once the run continues.  Indices are not stable: use id.");
  column(grains, "sx", &Particles::sx, "reduced x position s (x = L s), not wrapped since the last neighbour rebuild");
  column(grains, "sy", &Particles::sy, "reduced y position");
  column(grains, "sz", &Particles::sz, "reduced z position");
  column(grains, "vx", &Particles::vx, "fluctuating velocity v' (m/s), affine part removed");
  column(grains, "vy", &Particles::vy, "");
  column(grains, "vz", &Particles::vz, "");
  column(grains, "wx", &Particles::wx, "angular velocity (rad/s)");
  column(grains, "wy", &Particles::wy, "");
  column(grains, "wz", &Particles::wz, "");
  column(grains, "fx", &Particles::fx, "net contact force (N)");
  column(grains, "fy", &Particles::fy, "");
  column(grains, "fz", &Particles::fz, "");
  column(grains, "radius", &Particles::radius, "radius (m)");
  column(grains, "mass", &Particles::mass, "mass (kg)");
  column(grains, "id", &Particles::id, "stable id");
  grains.def_property_readonly("step", [](const GrainsView& v) { return v.step; })
      .def("__len__", [](const GrainsView& v) { return v.check().particles.size(); })
      .def(
          "positions",
          [](const GrainsView& v) {
            const System& s = v.check();
            py::array_t<double> out({static_cast<py::ssize_t>(s.particles.size()), py::ssize_t(3)});
            auto o = out.mutable_unchecked<2>();
            for (std::size_t k = 0; k < s.particles.size(); ++k) {
              const auto r = s.position(k);
              for (int a = 0; a < 3; ++a) o(k, a) = r[a];
            }
            return out;
          },
          "Real positions (m), wrapped into [0, L): an (N, 3) copy.")
      .def(
          "coordination", [](const GrainsView& v) { return v.check().coordination(); },
          "Interactions (contacts and distant menisci) per grain (copy).")
      .def("_address", [](const GrainsView& v, const std::string& name) { return address_of(v.check(), name); });

  py::class_<ContactsView> contacts(
      m, "Contacts",
      "Read-only views (no copy) of the contact store at one state: every pair of the Verlet list, i < j; the "
      "forces are those of the last evaluation for the pairs in range (mask `active`).");
  pair_column(contacts, "i", &ContactStore::i, "first grain (index into Grains)");
  pair_column(contacts, "j", &ContactStore::j, "second grain");
  pair_column(contacts, "fx", &ContactStore::fx, "force exerted by i on j (N)");
  pair_column(contacts, "fy", &ContactStore::fy, "");
  pair_column(contacts, "fz", &ContactStore::fz, "");
  pair_column(contacts, "fn", &ContactStore::fn, "normal force (N, repulsive > 0)");
  pair_column(contacts, "state", &ContactStore::state, "ContactFlag bits (1 in range, 2 touching, 4 distant, ...)");
  pair_column(contacts, "shx", &ContactStore::shx, "periodic image of j (cells)");
  pair_column(contacts, "shy", &ContactStore::shy, "");
  pair_column(contacts, "shz", &ContactStore::shz, "");
  contacts.def_property_readonly("step", [](const ContactsView& v) { return v.step; })
      .def("__len__", [](const ContactsView& v) { return v.check().contacts.size(); })
      .def(
          "active", [](const ContactsView& v) { return flag_mask(v.check(), kInRange, kTouching | kDistant); },
          "Pairs that interact: touching, or held by a meniscus at a distance (copy).")
      .def(
          "touching", [](const ContactsView& v) { return flag_mask(v.check(), kInRange | kTouching, 0); },
          "Pairs in contact, h > 0 (copy).")
      .def(
          "meniscus", [](const ContactsView& v) { return flag_mask(v.check(), kInRange | kDistant, 0); },
          "Pairs held by a meniscus at a distance D > 0, the zd pairs (copy).")
      .def(
          "normal", [](const ContactsView& v) { return normals(v.check()); },
          "Unit vectors n from i to j, (M, 3) copy.")
      .def(
          "tangential",
          [](const ContactsView& v) {
            const System& s = v.check();
            py::array_t<double> n = normals(s);
            auto o = n.mutable_unchecked<2>();
            const ContactStore& c = s.contacts;
            if (c.fx.size() != c.size() || c.fn.size() != c.size())
              raise(g_error, "the contact store holds no pair forces yet (no force evaluation since it was built)");
            for (std::size_t q = 0; q < c.size(); ++q) {
              const double f[3] = {c.fx[q], c.fy[q], c.fz[q]};
              for (int k = 0; k < 3; ++k) o(q, k) = f[k] - c.fn[q] * o(q, k);
            }
            return n;
          },
          "Tangential force on j, F - fn n, (M, 3) copy.")
      .def("_address", [](const ContactsView& v, const std::string& name) { return address_of(v.check(), name); });

  py::class_<PyRun>(m, "Run", "A run, as `wetdem run`: the same folder, the same bits.")
      .def(py::init([](const PyRecipe& recipe, const std::string& out, int threads, bool overwrite,
                       py::object callback) {
             auto r = std::make_unique<PyRun>();
             r->callback = std::move(callback);
             io::Run::Options o = r->options(threads, overwrite);
             o.out = out;
             io::Recipe fresh = recipe.resolve(recipe.overrides);  // protocols hold state: one set per run
             r->build([&] { return std::make_unique<io::Run>(std::move(fresh), o); });
             return r;
           }),
           py::arg("recipe"), py::kw_only(), py::arg("out"), py::arg("threads") = 1, py::arg("overwrite") = false,
           py::arg("callback") = py::none(),
           "A new run into the folder `out` (refused if not empty, unless overwrite).  callback(table, row) is "
           "called after every row a protocol writes (one per equilibrated level in curve.csv), row a dict.")
      .def_static(
          "resume",
          [](const std::string& dir, int threads, py::object callback) {
            auto r = std::make_unique<PyRun>();
            r->callback = std::move(callback);
            io::Run::Options o = r->options(threads, false);
            r->build([&] { return io::Run::resume(dir, o); });
            return r;
          },
          py::arg("dir"), py::kw_only(), py::arg("threads") = 1, py::arg("callback") = py::none(),
          "Continues the run in `dir` from its checkpoint, as `wetdem run --resume`.")
      .def("run", &PyRun::execute,
           "Runs the remaining stages; True when finished.  Ctrl-C (or SIGTERM) writes a checkpoint and raises "
           "KeyboardInterrupt.")
      .def("stage", &PyRun::stage,
           "Runs to the end of the current stage (the next call starts the next stage); True when the run is "
           "finished.")
      .def("step", &PyRun::step, py::arg("n") = 1,
           "Advances n time steps, through the stages, fewer only at the end of the run, and returns the number "
           "made; the checks of the step reached are made.  The same bits as run().")
      .def("close", &PyRun::close,
           "Releases the run folder (its lock) and the run's memory; views and the run are unusable after.  A run "
           "stepped and not finished is checkpointed first (resume continues from there).")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PyRun& r, py::args) { r.close(); })
      .def_property(
          "callback", [](const PyRun& r) { return r.callback; }, [](PyRun& r, py::object f) { r.callback = f; })
      .def("grains", [](py::object self) { return make_view<GrainsView>(self, "grains"); })
      .def("contacts", [](py::object self) { return make_view<ContactsView>(self, "contacts"); })
      .def_property_readonly("steps", [](const PyRun& r) { return r.system().step; }, "time steps made (the step count)")
      .def_property_readonly("time", [](const PyRun& r) { return r.system().time; }, "simulated time (s)")
      .def_property_readonly("done", [](const PyRun& r) { return r.get().done(); }, "every stage has ended")
      .def_property_readonly("stage_index", [](const PyRun& r) { return r.get().stage_index(); },
                             "the current stage, an index into stages (len(stages) when done)")
      .def_property_readonly(
          "protocol",
          [](const PyRun& r) -> py::object {
            const io::Run& x = r.get();
            if (x.done()) return py::none();
            return py::str(x.recipe().protocols.at(x.stage_index()).name);
          },
          "the protocol of the current stage (None when done)")
      .def_property_readonly(
          "stages",
          [](const PyRun& r) {
            std::vector<std::string> names;
            for (const auto& u : r.get().recipe().protocols) names.push_back(u.name);
            return names;
          },
          "the protocol of every stage")
      .def_property_readonly(
          "progress",
          [](const PyRun& r) -> py::object {
            const std::optional<StageProgress> p = r.get().progress();
            if (!p) return py::none();
            py::dict d;
            d["status"] = p->status;
            d["steps_left"] = p->steps_left;
            d["fraction"] = p->fraction;
            return d;
          },
          "the current stage's progress (status, steps_left, fraction; NaN: unknown), None before it begins")
      .def_property_readonly("L", [](const PyRun& r) { return r.system().cell.L; }, "cell edges (m)")
      .def_property_readonly("dir", [](const PyRun& r) { return r.get().output_dir().string(); })
      .def_property_readonly("resolved", [](const PyRun& r) { return from_json(r.get().recipe().resolved); })
      .def_property_readonly("scales", [](const PyRun& r) {
        const Scales& s = r.get().scales();
        py::dict d;
        d["a"] = s.a;
        d["F0"] = s.F0;
        d["m_a"] = s.m_a;
        d["D_r"] = s.D_r;
        d["V_star"] = s.V_star();
        return d;
      });

  m.def(
      "_checkpoint_sections",
      [](const std::string& path) {
        const io::CheckpointReader r(path);  // checksums verified
        py::dict out;
        for (const std::string& name : r.names()) {
          std::vector<char> b;
          r.get(name, b);
          out[py::str(name)] = py::bytes(b.data(), b.size());
        }
        return out;
      },
      py::arg("path"), "The sections of a checkpoint file by name, as bytes (for tests).");
  m.def("modules", &list_modules, py::arg("paths") = std::vector<std::string>{},
        "Every module found (kind, name, version, file, parameters), as `wetdem modules`.");
}
