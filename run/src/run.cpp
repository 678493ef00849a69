// The run driver (see wetdem/run/run.hpp).
#include "wetdem/run/run.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <set>

#include <atomic>
#include <csignal>
#include <ctime>
#include <iostream>
#include <sstream>

#include "wetdem/io/checkpoint.hpp"
#include "wetdem/io/csv.hpp"
#include "wetdem/io/files.hpp"
#include "wetdem/io/plot.hpp"
#include "wetdem/io/snapshot.hpp"
#include "wetdem/format.hpp"
#include "wetdem/random.hpp"
#include "wetdem/version.hpp"

namespace wetdem::io {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

/// An append-only CSV table, written with O_APPEND and flushed to disk
/// before every checkpoint (so that the recorded size is on disk too).
class CsvTable final : public TableOutput {
 public:
  /// With `energy`, the energy budget's columns end the header and its values each row.
  CsvTable(fs::path path, const std::vector<std::string>& header, bool append, const System* energy = nullptr)
      : path_(std::move(path)), header_(header), energy_(energy) {
    if (energy_ != nullptr)
      for (const std::string& c : EnergyBudget::column_names()) header_.push_back(c);
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | (append ? 0 : O_TRUNC), 0644);
    if (fd_ < 0) throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
    if (!append) write_line(header_);
  }
  ~CsvTable() override {
    if (fd_ >= 0) ::close(fd_);
  }
  CsvTable(const CsvTable&) = delete;
  CsvTable& operator=(const CsvTable&) = delete;
  void write_row(const std::vector<std::string>& cells) override {
    if (energy_ == nullptr) return write_line(cells);
    std::vector<std::string> row = cells;
    for (double v : energy_->energy().values()) row.push_back(std::isnan(v) ? "nan" : shortest(v));
    write_line(row);
  }
  /// Flushes to disk; returns the size of the file.
  std::uintmax_t sync() {
    if (::fdatasync(fd_) != 0) throw std::runtime_error("cannot flush " + path_.string() + ": " + std::strerror(errno));
    return fs::file_size(path_);
  }
  const fs::path& path() const override { return path_; }
  std::function<void(const std::vector<std::string>&, const std::vector<std::string>&)> on_row;  // after the header

 private:
  void write_line(const std::vector<std::string>& cells) {
    const std::string line = csv_row(cells);
    std::size_t done = 0;
    while (done < line.size()) {
      const ssize_t w = ::write(fd_, line.data() + done, line.size() - done);
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) throw std::runtime_error("cannot write " + path_.string() + ": " + std::strerror(errno));
      done += static_cast<std::size_t>(w);
    }
    if (on_row) on_row(header_, cells);
  }

  fs::path path_;
  std::vector<std::string> header_;
  const System* energy_;
  int fd_ = -1;
};

/// A table name is a plain file name inside the output folder, and not one
/// of the run's own files.
void check_table_name(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == ".." || name[0] == '.')
    throw RecipeError("", "output table name '" + name + "' must be a plain file name inside the output folder");
  for (const char* own : {"run.json", "log.txt", "checkpoint.bin", "checkpoint.bin.tmp", "states", FolderLock::kFile})
    if (name == own) throw RecipeError("", "output table name '" + name + "' is one of the run's own files");
}

std::string now_iso() {
  std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

const char* kCheckpoint = "checkpoint.bin";

}  // namespace

void validate_stages(const Recipe& r, const Scales& sc) {
  for (std::size_t k = 0; k < r.protocol_objects.size(); ++k) {
    try {
      r.protocol_objects[k]->validate(sc);
    } catch (const ParamError& e) {
      throw RecipeError(r.protocols[k].pointer + (e.key().empty() ? "" : "/" + e.key()), e.what());
    }
  }
}

/// Installed for a Run's whole life, so that a stop request while it is
/// built or reads its checkpoint is kept until the first checkpoint point.
struct Run::StopSignals {
  using Handler = void (*)(int);
  Handler old_int, old_term;
  StopSignals() {
    g_stop_signal = 0;
    old_int = std::signal(SIGINT, on_stop_signal);
    old_term = std::signal(SIGTERM, on_stop_signal);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
  }
};

Run::Run(Recipe recipe, Options opt) : Run(std::move(recipe), std::move(opt), nullptr) {}

Run::Run(Recipe recipe, Options opt, std::unique_ptr<FolderLock> lock)
    : signals_(std::make_unique<StopSignals>()),
      lock_(std::move(lock)),
      recipe_(std::move(recipe)),
      opt_(std::move(opt)),
      dir_(opt_.out) {
  const bool resuming = lock_ != nullptr;
  // Everything that can be refused is checked before the folder is touched.
  build_system(recipe_, system_, opt_.threads);
  scales_ = make_scales(recipe_, system_);
  validate_recipe(recipe_, summarize(system_.particles), scales_);
  integrator_.reset(recipe_.integrator.info.descriptor->create_integrator(recipe_.integrator.params));
  if (const auto& src = recipe_.particles.from; src && !resuming &&
      src->recipe.value("integrator", json::object()).value("name", std::string()) == recipe_.integrator.name) {
    try {  // the same integrator continues from its state
      integrator_->load_state(state_from_json(src->meta.at("integrator"), src->checkpoint->where() + "meta, integrator: "));
    } catch (const std::exception& e) {
      throw RecipeError("/particles/from", e.what());
    }
  }
  stage_state_.assign(recipe_.protocols.size(), std::nullopt);
  std::error_code ec;
  if (!resuming) {
    if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec))
      throw RecipeError("", "--out " + dir_.string() + " exists and is not a folder");
    const auto refuse_non_empty = [&] {
      if (fs::is_directory(dir_, ec) && !empty_but_lock(dir_) && !opt_.overwrite)
        throw RecipeError("", "output folder " + dir_.string() +
                                  " is not empty: wetdem does not overwrite results it did not write. Choose another "
                                  "--out, resume it with --resume, or pass --overwrite");
    };
    refuse_non_empty();
    fs::create_directories(dir_, ec);
    if (ec) throw std::runtime_error("cannot create " + dir_.string() + ": " + ec.message());
    lock_ = std::make_unique<FolderLock>(dir_);  // before anything is written
    refuse_non_empty();                          // again: another process may have written meanwhile
    if (!empty_but_lock(dir_)) remove_previous_run();
  }
  log_.open(dir_ / "log.txt", std::ios::app);
  last_checkpoint_ = last_progress_ = std::chrono::steady_clock::now();
  if (!resuming) write_run_json();
}

void Run::remove_previous_run() {
  // --overwrite: what a previous wetdem run wrote here goes (its checkpoint
  // must never be resumed with another recipe); other files stay.
  std::vector<std::string> names = {"run.json", "log.txt", "checkpoint.bin", "checkpoint.bin.tmp", "states"};
  std::error_code ec;
  if (fs::exists(dir_ / "run.json", ec)) {
    try {  // the files its stages declared
      const json old = json::parse(read_file(dir_ / "run.json"));
      for (const auto& n : old.at("wetdem").at("outputs")) names.push_back(n.get<std::string>());
    } catch (const std::exception&) {
    }
  }
  for (const auto& n : names) {
    if (n.empty() || n.find('/') != std::string::npos || n[0] == '.') continue;
    fs::remove_all(dir_ / n, ec);
  }
}

Run::~Run() = default;

std::unique_ptr<Run> Run::resume(const fs::path& dir, Options opt) {
  const fs::path rj = dir / "run.json";
  std::error_code ec;
  if (!fs::exists(rj, ec)) throw RecipeError("", "--resume " + dir.string() + ": no run.json (not a wetdem output folder)");
  if (!fs::is_regular_file(rj, ec)) throw RecipeError("", rj.string() + " is not a file (a run folder's run.json is)");
  auto lock = std::make_unique<FolderLock>(dir);  // before anything is read or written
  const std::string text = read_file(rj);
  if (text.find_first_not_of(std::string(" \t\r\n\0", 5)) == std::string::npos)
    throw RecipeError("", rj.string() + " is " + (text.empty() ? "empty" : "blank or zeroed") + " (" +
                              std::to_string(text.size()) + " bytes): the run folder is damaged");
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) {
    std::string why;
    try {
      const json again = json::parse(text);  // for the parser's message
    } catch (const json::exception& e) {
      why = e.what();
    }
    throw RecipeError("", rj.string() + " is not valid JSON (truncated or damaged?): " + why);
  }
  if (!j.is_object()) throw RecipeError("", rj.string() + " holds no recipe (not a JSON object)");
  const std::string identity = recipe_identity(j);  // of what run.json holds now
  Recipe r = parse_recipe(std::move(j), dir);
  r.file = rj;
  opt.out = dir;
  std::unique_ptr<Run> run(new Run(std::move(r), std::move(opt), std::move(lock)));
  run->folder_identity_ = identity;
  run->load_checkpoint();
  return run;
}

void Run::write_run_json() {
  json j = recipe_.resolved;
  json mods = json::array();
  auto add = [&](const ModuleUse& u) {
    mods.push_back({{"kind", to_string(u.info.descriptor->kind)},
                    {"name", u.name},
                    {"version", u.info.descriptor->version},
                    {"file", u.info.file.string()}});
  };
  for (const auto& u : recipe_.laws) add(u);
  add(recipe_.integrator);
  for (const auto& u : recipe_.protocols) add(u);
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  j["wetdem"] = {{"version", WETDEM_VERSION},
                 {"git_revision", WETDEM_GIT_REVISION},
                 {"abi", kAbiVersion},
                 {"identity", recipe_identity(recipe_.resolved)},  // what the checkpoints must match
                 {"recipe_file", recipe_.file.string()},
                 {"command", opt_.command},
                 {"threads", opt_.threads},
                 {"started", now_iso()},
                 {"modules", mods},
                 {"outputs", declared_outputs()},
                 {"scales",
                  {{"a", num(scales_.a)},
                   {"rho", num(scales_.rho)},
                   {"m_a", num(scales_.m_a)},
                   {"F0", num(scales_.F0)},
                   {"D_r", num(scales_.D_r)},
                   {"V_star", num(scales_.V_star())},
                   {"E", num(scales_.E)},
                   {"nu", num(scales_.nu)},
                   {"K_N", num(scales_.K_N)}}}};
  if (const auto& src = recipe_.particles.from)  // the run whose final state this one continues
    j["wetdem"]["from"] = {{"folder", src->folder.string()},
                           {"identity", recipe_identity(src->recipe)},
                           {"title", src->recipe.value("title", std::string())},
                           {"step", system_.step},
                           {"stage_offset", src->stage_offset}};
  write_file_atomic(dir_ / "run.json", j.dump(2) + "\n");
}

std::uint64_t Run::seed() const {
  // a run from another's state numbers its stages after the source's, as one recipe of both would
  const std::size_t offset = recipe_.particles.from ? recipe_.particles.from->stage_offset : 0;
  return derive_seed(recipe_.seed, "stage" + std::to_string(stage_ + offset));
}

std::vector<std::string> Run::declared_outputs() const {
  std::vector<std::string> names;
  for (const auto& p : recipe_.protocol_objects) {
    for (const TableSpec& t : p->tables()) names.push_back(t.name);
    for (const PlotDecl& d : p->plots()) {
      names.push_back(d.file);
      names.push_back(fs::path(d.file).replace_extension(".gp").string());
    }
  }
  return names;
}

void Run::open_tables(const Protocol& p) {
  for (const TableSpec& spec : p.tables()) {
    if (tables_.count(spec.name)) continue;  // an earlier stage's (e.g. two compress stages)
    check_table_name(spec.name);
    const bool append = resumed_sizes_.count(spec.name) > 0;
    auto t = std::make_unique<CsvTable>(dir_ / spec.name, spec.header, append,
                                        spec.energy_budget && system_.energy_budget() ? &system_ : nullptr);
    if (opt_.on_row) t->on_row = [this, name = spec.name](const auto& h, const auto& cells) { opt_.on_row(name, h, cells); };
    tables_.emplace(spec.name, std::move(t));
  }
}

TableOutput& Run::table(const std::string& name) {
  const auto it = tables_.find(name);
  if (it == tables_.end())
    throw std::logic_error("stage " + recipe_.protocols.at(stage_).name + " writes table " + name +
                           ", which it did not declare (Protocol::tables())");
  return *it->second;
}

void Run::log(const std::string& line) {
  log_ << now_iso() << " " << line << std::endl;
  if (opt_.on_log) return opt_.on_log(line, false);
  if (progress_shown_ && isatty(STDERR_FILENO)) std::cerr << "\r\033[K";
  progress_shown_ = false;
  std::cerr << line << std::endl;
}

void Run::show_progress(const std::string& line) {
  if (opt_.on_log) return opt_.on_log(line, true);
  if (isatty(STDERR_FILENO)) {
    std::cerr << "\r\033[K" << line << std::flush;
    progress_shown_ = true;
  } else {
    std::cerr << line << '\n' << std::flush;
  }
}

bool Run::stop_requested() const { return g_stop_signal.load() != 0; }

void Run::safe_point(const Protocol& p, bool level_end) {
  const auto now = std::chrono::steady_clock::now();
  if (!level_end && !opt_.quiet &&
      std::chrono::duration<double>(now - last_progress_).count() >= recipe_.output.progress_seconds) {
    last_progress_ = now;
    const double seconds = std::chrono::duration<double>(now - stage_wall_start_).count();
    const double rate = static_cast<double>(system_.step - stage_first_step_) / std::max(seconds, 1e-9);
    show_progress(progress_text(p.progress(system_), rate, seconds));
  }
  const double minutes = std::chrono::duration<double>(now - last_checkpoint_).count() / 60.0;
  const bool due = recipe_.output.checkpoint_minutes > 0 && minutes >= recipe_.output.checkpoint_minutes;
  if (level_end || due || stop_requested()) write_checkpoint();
  if (stop_requested()) throw StopRequested{};
}

void Run::write_checkpoint() {
  CheckpointWriter w;
  json tables = json::object();
  for (const auto& [name, t] : tables_) tables[name] = static_cast<CsvTable&>(*t).sync();
  json modules = json::array();
  for (const auto& u : recipe_.laws) modules.push_back({u.name, u.info.descriptor->version});
  for (const auto& u : recipe_.protocols) modules.push_back({u.name, u.info.descriptor->version});
  json stages = json::array();
  for (std::size_t k = 0; k < recipe_.protocol_objects.size(); ++k)
    stages.push_back(k == stage_ ? state_to_json(recipe_.protocol_objects[k]->save_state()) : json());
  w.put_json("meta", {{"run_format", kRunFormat},
                      {"wetdem", WETDEM_VERSION},
                      {"git_revision", WETDEM_GIT_REVISION},
                      {"stage", stage_},
                      {"stage_state", stages},
                      {"loop", {{"check_pending", loop_.check_pending}, {"continued_at", loop_.continued_at}}},
                      {"integrator", state_to_json(integrator_->save_state())},
                      {"tables", tables},
                      {"recipe", recipe_identity(recipe_.resolved)},
                      {"modules", modules},
                      {"written", now_iso()}});
  save_system(w, system_);
  w.commit(dir_ / kCheckpoint);
  last_checkpoint_ = std::chrono::steady_clock::now();
}

void Run::load_checkpoint() {
  const fs::path f = dir_ / kCheckpoint;
  if (!fs::exists(f)) {
    log("resume: no checkpoint in " + dir_.string() + ", starting from the beginning");
    return;
  }
  const CheckpointReader r(f);
  if (r.format() < 2) log("resume: " + f.string() + " has no checksums (written by an older wetdem): not verified");
  const json meta = r.get_json("meta");
  if (!meta.is_object() || meta.value("run_format", 0) != kRunFormat)
    throw CheckpointError(r.where() + "run format " + (meta.is_object() ? meta.value("run_format", json(1)).dump() : "?") +
                          ", this wetdem resumes run format " + std::to_string(kRunFormat) +
                          " only (the stage loop and StateRecord states): it was written by an older wetdem; run the "
                          "recipe again, or resume it with the wetdem that wrote it");
  try {
    // The checkpoint must belong to the recipe run.json holds now (an edited
    // run.json is refused), hashed as it is written, so a newer wetdem that
    // resolves more defaults still resumes an older run.
    const std::string written = meta.value("recipe", std::string());
    if (written.empty())
      log("resume: " + f.string() + " records no recipe identity (written by an older wetdem): not checked");
    else if (written != folder_identity_)
      throw CheckpointError(f.string() + " was written by another recipe than " + (dir_ / "run.json").string() +
                            " holds now: it cannot be resumed with it (was run.json edited, or the folder reused "
                            "with --overwrite?)");
    load_system(r, system_);
    stage_ = meta.at("stage").get<std::size_t>();
    if (stage_ > stage_state_.size()) throw CheckpointError(r.where() + "meta: stage " + std::to_string(stage_) +
                                                            " beyond the recipe's " +
                                                            std::to_string(stage_state_.size()) + " stages");
    const json& st = meta.at("stage_state");
    loop_.check_pending = meta.at("loop").at("check_pending").get<bool>();
    loop_.continued_at = meta.at("loop").at("continued_at").get<std::int64_t>();
    for (std::size_t k = 0; k < st.size() && k < stage_state_.size(); ++k)
      if (!st[k].is_null()) stage_state_[k] = state_from_json(st[k], r.where() + "meta, stage " + std::to_string(k) + ": ");
    integrator_->load_state(state_from_json(meta.at("integrator"), r.where() + "meta, integrator: "));
    for (auto it = meta.at("tables").begin(); it != meta.at("tables").end(); ++it) {
      const std::uintmax_t size = it.value().get<std::uintmax_t>();
      check_table_name(it.key());
      std::error_code ec;
      const std::uintmax_t now = fs::file_size(dir_ / it.key(), ec);
      if (ec || now < size)
        throw CheckpointError((dir_ / it.key()).string() + " is shorter than at the checkpoint (" +
                              std::to_string(ec ? 0 : now) + " < " + std::to_string(size) + " bytes)");
      resumed_sizes_[it.key()] = size;
    }
    for (const auto& [name, size] : resumed_sizes_) truncate_file(dir_ / name, size);  // all checked first
  } catch (const json::exception& e) {
    throw CheckpointError(r.where() + "section meta is malformed: " + e.what());
  } catch (const RecipeError& e) {
    throw CheckpointError(r.where() + "section meta: " + e.what());
  } catch (const StateError& e) {
    throw CheckpointError(r.where() + "section meta: " + e.what());
  }
  std::ostringstream m;
  m << "resumed from " << f.string() << " (stage " << stage_ << ", step " << system_.step << ", t = " << system_.time
    << " s)";
  log(m.str());
}

void Run::write_state(const std::string& stem, double label_value) {
  if (!recipe_.output.vtk && !recipe_.output.xyz && !recipe_.output.lammps) return;
  const System& s = system_;
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto r = s.position(k);
    x[k] = r[0];
    y[k] = r[1];
    z[k] = r[2];
  }
  const std::vector<int> coord = s.coordination();
  const ContactStore& c = s.contacts;
  std::vector<std::uint32_t> ci, cj;
  std::vector<double> dx, dy, dz, fn, ftx, fty, ftz;
  std::vector<std::uint8_t> kind;
  for (std::size_t q = 0; q < c.size(); ++q) {
    const std::uint8_t f = c.state[q];
    if (!(f & kInRange) || !(f & (kTouching | kDistant))) continue;
    const std::uint32_t a = c.i[q], b = c.j[q];
    const double d[3] = {s.cell.L[0] * (p.sx[b] + c.shx[q] - p.sx[a]), s.cell.L[1] * (p.sy[b] + c.shy[q] - p.sy[a]),
                         s.cell.L[2] * (p.sz[b] + c.shz[q] - p.sz[a])};
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    ci.push_back(a);
    cj.push_back(b);
    dx.push_back(d[0]);
    dy.push_back(d[1]);
    dz.push_back(d[2]);
    fn.push_back(c.fn[q]);
    const double nx = d[0] / r, ny = d[1] / r, nz = d[2] / r;
    ftx.push_back(c.fx[q] - c.fn[q] * nx);
    fty.push_back(c.fy[q] - c.fn[q] * ny);
    ftz.push_back(c.fz[q] - c.fn[q] * nz);
    kind.push_back((f & kTouching) ? 0 : 1);
  }
  SnapshotView v;
  v.n = n;
  v.x = x.data(); v.y = y.data(); v.z = z.data();
  v.radius = p.radius.data();
  v.vx = p.vx.data(); v.vy = p.vy.data(); v.vz = p.vz.data();
  v.wx = p.wx.data(); v.wy = p.wy.data(); v.wz = p.wz.data();
  v.fx = p.fx.data(); v.fy = p.fy.data(); v.fz = p.fz.data();
  v.id = p.id.data();
  v.coordination = coord.data();
  for (int a = 0; a < 3; ++a) v.L[a] = s.cell.L[a];
  v.time = s.time;
  v.step = s.step;
  v.m = ci.size();
  v.ci = ci.data(); v.cj = cj.data();
  v.dx = dx.data(); v.dy = dy.data(); v.dz = dz.data();
  v.fn = fn.data();
  v.ftx = ftx.data(); v.fty = fty.data(); v.ftz = ftz.data();
  v.kind = kind.data();
  const fs::path states = dir_ / "states";
  fs::create_directories(states);
  // The collection's timestep is the simulated time, which grows through the
  // whole run, so states of different stages (aggregated, load_00, ...) never
  // share a ParaView time step; label_value is not used (the stem names the level).
  (void)label_value;
  if (recipe_.output.vtk) write_vtk_snapshot(states, stem, "states", s.time, v);
  if (recipe_.output.xyz) write_xyz_snapshot(states / (stem + ".xyz"), v);
  if (recipe_.output.lammps) write_lammps_snapshot(states / (stem + ".dump"), states / (stem + "_pairs.dump"), v);
}

void Run::draw_plots() {
  std::map<std::string, std::string> drawn;  // table -> the plots drawn from it, for the log
  std::set<std::string> files;
  for (const auto& p : recipe_.protocol_objects)
    for (const PlotDecl& d : p->plots()) {
      if (!tables_.count(d.table) || !files.insert(d.file).second) continue;  // declared twice
      std::string why;
      if (plot_declared(d, dir_, &why))
        (drawn[d.table] += drawn[d.table].empty() ? "" : ", ") += d.file;
      else
        log("plots not drawn (" + why + ")");
    }
  for (const auto& [table, files] : drawn) log("plots: " + files + " from " + table);
}

void Run::start_stage(Protocol& p) {
  if (stage_state_[stage_]) {
    try {
      p.load_state(*stage_state_[stage_]);
    } catch (const StateError& e) {
      throw CheckpointError("checkpoint " + (dir_ / kCheckpoint).string() + ": stage " + std::to_string(stage_) + " (" +
                            recipe_.protocols[stage_].name + "): " + e.what());
    }
    stage_state_[stage_].reset();
  }
  open_tables(p);
  // the laws' parameters of this stage (/protocol/k/contact_laws), in force until the next stage begins
  const auto& laws = recipe_.stage_law_objects.at(stage_);
  for (std::size_t k = 0; k < laws.size(); ++k)
    if (system_.laws()[k].law != laws[k]) system_.replace_law(k, laws[k]);
  const json& stage = recipe_.resolved.at("protocol").at(stage_);
  const bool own = stage.contains("contact_laws") && !stage["contact_laws"].empty();
  log("stage " + std::to_string(stage_) + ": " + recipe_.protocols[stage_].name +
      (own ? ", with the laws' parameters " + stage["contact_laws"].dump() : ""));
  stage_wall_start_ = std::chrono::steady_clock::now();
  stage_first_step_ = system_.step;
}

int Run::advance(std::int64_t stop_at, bool one_stage) {
  try {
    while (!done()) {
      Protocol& p = *recipe_.protocol_objects[stage_];
      if (!loop_.begun) start_stage(p);
      if (!run_stage(p, *this, loop_, stop_at - system_.step)) {  // the budget is spent, between two steps
        if (stop_requested()) {
          write_checkpoint();
          throw StopRequested{};
        }
        return 0;
      }
      ++stage_;
      if (!done()) {
        write_checkpoint();  // the next stage starts from a checkpoint
        if (stop_requested()) throw StopRequested{};
      }
      if (one_stage) break;
    }
  } catch (const StopRequested&) {
    log("stopped on request at step " + std::to_string(system_.step) + "; continue with: wetdem run --resume " +
        dir_.string());
    return 3;
  }
  if (done() && !finished_) {
    finished_ = true;
    write_checkpoint();
    if (recipe_.output.plots) draw_plots();
    log("finished: " + std::to_string(system_.step) + " steps, t = " + fmt(system_.time) + " s");
  }
  return 0;
}

int Run::execute() { return advance(std::numeric_limits<std::int64_t>::max(), false); }

int Run::step(std::int64_t n) {
  const std::int64_t max = std::numeric_limits<std::int64_t>::max();
  return advance(n >= max - system_.step ? max : system_.step + std::max<std::int64_t>(n, 0), false);
}

int Run::stage() { return advance(std::numeric_limits<std::int64_t>::max(), true); }

std::optional<StageProgress> Run::progress() const {
  if (done() || !loop_.begun) return std::nullopt;
  return recipe_.protocol_objects[stage_]->progress(system_);
}

void Run::clear_stop_request() { g_stop_signal = 0; }

}  // namespace wetdem::io
