// Checkpoint container and System state (see wetdem/io/checkpoint.hpp).
#include "wetdem/io/checkpoint.hpp"

#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "wetdem/hash.hpp"
#include "wetdem/io/files.hpp"

namespace wetdem::io {

using nlohmann::json;
namespace fs = std::filesystem;

static const char kMagic[8] = {'W', 'E', 'T', 'D', 'E', 'M', 'C', 'K'};
static constexpr std::uint32_t kFormat = 2;  // 2: section count and checksums

void CheckpointWriter::put_bytes(const std::string& name, const void* data, std::size_t bytes) {
  const std::size_t start = buffer_.size();
  const std::uint32_t n = static_cast<std::uint32_t>(name.size());
  const std::uint64_t b = bytes;
  buffer_.append(reinterpret_cast<const char*>(&n), sizeof n);
  buffer_.append(name);
  buffer_.append(reinterpret_cast<const char*>(&b), sizeof b);
  if (bytes) buffer_.append(static_cast<const char*>(data), bytes);
  const std::uint64_t sum = hash64(std::string_view(buffer_).substr(start));
  buffer_.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  ++count_;
}

void CheckpointWriter::put_json(const std::string& name, const json& j) {
  const std::string s = j.dump();
  put_bytes(name, s.data(), s.size());
}

void CheckpointWriter::commit(const fs::path& file) const {
  std::string out(kMagic, sizeof kMagic);
  out.append(reinterpret_cast<const char*>(&kFormat), sizeof kFormat);
  out.append(reinterpret_cast<const char*>(&count_), sizeof count_);
  out += buffer_;
  write_file_atomic(file, out);
}

CheckpointReader::CheckpointReader(const fs::path& file) : name_(file.string()) {
  std::string data;
  try {
    data = read_file(file);
  } catch (const std::exception& e) {
    throw CheckpointError(e.what());
  }
  parse(data, true);
}

CheckpointReader CheckpointReader::from_bytes(std::string data, const std::string& name, bool verify) {
  CheckpointReader r;
  r.name_ = name;
  r.parse(data, verify);
  return r;
}

void CheckpointReader::parse(const std::string& data, bool verify) {
  // Every bound is checked as "n > size - pos" (pos <= size holds), never as
  // "pos + n > size", which a crafted n wraps past 2^64.
  auto bad = [&](const std::string& why) { return CheckpointError(where() + why); };
  const std::size_t size = data.size();
  if (size < sizeof kMagic + 4 || data.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0)
    throw bad(size == 0 ? "empty file" : "not a wetdem checkpoint");
  std::memcpy(&format_, data.data() + sizeof kMagic, 4);
  if (format_ != 1 && format_ != kFormat)
    throw bad("format " + std::to_string(format_) + ", this wetdem reads 1 and " + std::to_string(kFormat));
  std::size_t pos = sizeof kMagic + 4;
  std::uint64_t count = 0;
  if (format_ >= 2) {
    if (size - pos < 8) throw bad("truncated (no section count)");
    std::memcpy(&count, data.data() + pos, 8);
    pos += 8;
  }
  std::uint64_t read = 0;
  while (pos < size) {
    const std::size_t start = pos;
    std::uint32_t n;
    std::uint64_t b;
    if (size - pos < 4) throw bad("truncated after " + std::to_string(read) + " sections");
    std::memcpy(&n, data.data() + pos, 4);
    pos += 4;
    if (n > size - pos || 8 > size - pos - n) throw bad("truncated after " + std::to_string(read) + " sections");
    std::string name = data.substr(pos, n);
    pos += n;
    std::memcpy(&b, data.data() + pos, 8);
    pos += 8;
    const std::size_t tail = format_ >= 2 ? 8 : 0;
    if (size - pos < tail || b > size - pos - tail) throw bad("section " + name + " is truncated");
    pos += b;
    if (format_ >= 2) {
      std::uint64_t sum;
      std::memcpy(&sum, data.data() + pos, 8);
      if (verify && sum != hash64(std::string_view(data).substr(start, pos - start)))
        throw bad("section " + name + " is damaged (checksum mismatch)");
      pos += 8;
    }
    if (sections_.count(name)) throw bad("section " + name + " appears twice");
    sections_[name] = data.substr(pos - tail - b, b);
    ++read;
  }
  if (format_ >= 2 && read != count)
    throw bad("holds " + std::to_string(read) + " sections, its header says " + std::to_string(count) +
              " (truncated?)");
}

const std::string& CheckpointReader::section(const std::string& name) const {
  auto it = sections_.find(name);
  if (it == sections_.end()) throw CheckpointError(where() + "no section " + name);
  return it->second;
}

json CheckpointReader::get_json(const std::string& name) const {
  json j = json::parse(section(name), nullptr, false);
  if (j.is_discarded()) throw CheckpointError(where() + "section " + name + " is not valid JSON");
  return j;
}

namespace {

std::string bits_of(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(u));
  return buf;
}

double double_of(const json& j, const std::string& where) {
  const std::string& t = j.get_ref<const std::string&>();
  if (t.size() != 16 || t.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw CheckpointError(where + "'" + t + "' is not the 16 hex digits of a double");
  const std::uint64_t u = std::stoull(t, nullptr, 16);
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

}  // namespace

json state_to_json(const StateRecord& r) {
  json out = json::array();
  for (const auto& [name, v] : r.entries()) {
    json value;
    switch (StateRecord::kind(v)) {
      case StateRecord::Kind::Real: value = bits_of(std::get<0>(v)); break;
      case StateRecord::Kind::Integer: value = std::get<1>(v); break;
      case StateRecord::Kind::Flag: value = std::get<2>(v); break;
      case StateRecord::Kind::Text: value = std::get<3>(v); break;
      case StateRecord::Kind::Reals:
        value = json::array();
        for (double x : std::get<4>(v)) value.push_back(bits_of(x));
        break;
      case StateRecord::Kind::Integers: value = std::get<5>(v); break;
    }
    out.push_back({name, StateRecord::kind_name(StateRecord::kind(v)), std::move(value)});
  }
  return out;
}

StateRecord state_from_json(const json& j, const std::string& where) {
  StateRecord r;
  if (j.is_null()) return r;
  try {
    if (!j.is_array()) throw CheckpointError(where + "a state record is a list of [name, kind, value]");
    for (const json& e : j) {
      if (!e.is_array() || e.size() != 3) throw CheckpointError(where + "a state entry is not [name, kind, value]");
      const std::string name = e[0].get<std::string>(), kind = e[1].get<std::string>();
      const json& v = e[2];
      const std::string at = where + "state value '" + name + "': ";
      if (kind == "real") {
        r.set_real(name, double_of(v, at));
      } else if (kind == "integer") {
        r.set_integer(name, v.get<std::int64_t>());
      } else if (kind == "flag") {
        r.set_flag(name, v.get<bool>());
      } else if (kind == "text") {
        r.set_text(name, v.get<std::string>());
      } else if (kind == "reals") {
        std::vector<double> x;
        for (const json& q : v) x.push_back(double_of(q, at));
        r.set_reals(name, std::move(x));
      } else if (kind == "integers") {
        r.set_integers(name, v.get<std::vector<std::int64_t>>());
      } else {
        throw CheckpointError(at + "unknown kind '" + kind + "'");
      }
    }
  } catch (const json::exception& e) {
    throw CheckpointError(where + "malformed state record: " + e.what());
  }
  return r;
}

std::string recipe_identity(const json& recipe) {
  json j = recipe;
  j.erase("wetdem");
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash64(j.dump())));
  return buf;
}

namespace {

template <class F>
void each_particle_column(F f, const Particles& p) {
  f("sx", p.sx); f("sy", p.sy); f("sz", p.sz); f("vx", p.vx); f("vy", p.vy); f("vz", p.vz);
  f("wx", p.wx); f("wy", p.wy); f("wz", p.wz); f("fx", p.fx); f("fy", p.fy); f("fz", p.fz);
  f("tx", p.tx); f("ty", p.ty); f("tz", p.tz); f("radius", p.radius); f("mass", p.mass);
  f("inertia", p.inertia); f("inv_mass", p.inv_mass); f("inv_inertia", p.inv_inertia);
}

template <class F>
void each_pair_result(F f, const ContactStore& c) {
  f("fx", c.fx); f("fy", c.fy); f("fz", c.fz); f("fn", c.fn); f("tix", c.tix); f("tiy", c.tiy);
  f("tiz", c.tiz); f("tjx", c.tjx); f("tjy", c.tjy); f("tjz", c.tjz);
}

template <class T>
std::vector<T>& mut(const std::vector<T>& v) { return const_cast<std::vector<T>&>(v); }

}  // namespace

void save_system(CheckpointWriter& w, const System& s) {
  each_particle_column([&](const char* n, const std::vector<double>& v) { w.put(std::string("particles/") + n, v); },
                       s.particles);
  w.put("particles/id", s.particles.id);
  const Cell& c = s.cell;
  std::vector<double> cell = {c.L[0], c.L[1], c.L[2], c.Ldot[0], c.Ldot[1], c.Ldot[2],
                              c.target_stress[0], c.target_stress[1], c.target_stress[2],
                              c.strain_rate[0], c.strain_rate[1], c.strain_rate[2],
                              c.mass, c.viscosity, c.max_strain_rate};
  w.put("cell/values", cell);

  std::vector<std::uint8_t> ctrl = {std::uint8_t(c.control[0]), std::uint8_t(c.control[1]), std::uint8_t(c.control[2])};
  w.put("cell/control", ctrl);
  const ContactStore& k = s.contacts;
  w.put("contacts/i", k.i);
  w.put("contacts/j", k.j);
  w.put("contacts/shx", k.shx);
  w.put("contacts/shy", k.shy);
  w.put("contacts/shz", k.shz);
  w.put("contacts/state", k.state);
  each_pair_result([&](const char* n, const std::vector<double>& v) { w.put(std::string("contacts/") + n, v); }, k);
  for (std::size_t col = 0; col < k.n_columns(); ++col) w.put("contacts/history/" + k.names[col], k.history[col]);
  w.put_json("contacts/columns", k.names);
  const NeighbourList& nl = s.neighbours;
  w.put("neighbours/ref_sx", nl.ref_sx);
  w.put("neighbours/ref_sy", nl.ref_sy);
  w.put("neighbours/ref_sz", nl.ref_sz);
  const InteractionCounts& n = s.counts();
  json sys = {{"step", s.step},
              {"last_sort", s.last_sort},
              {"forces_valid", s.forces_valid},
              {"neighbours", {{"rebuilds", nl.rebuilds_}, {"valid", nl.valid}}},
              {"counts", {n.touching, n.distant, n.sliding, n.in_range}}};
  w.put_json("system", sys);
  // Floating-point state as raw bits.
  std::vector<double> values = {s.dt,     s.time,   s.max_stiffness_over_mass(), nl.ref_L[0], nl.ref_L[1],
                                nl.ref_L[2], nl.skin, nl.range};
  values.insert(values.end(), s.virial().begin(), s.virial().end());
  w.put("system/values", values);
  if (s.energy_budget()) w.put("system/energy", s.energy().save());
}

namespace {

void load_system_sections(const CheckpointReader& r, System& s) {
  each_particle_column(
      [&](const char* n, const std::vector<double>& v) { r.get(std::string("particles/") + n, mut(v)); }, s.particles);
  r.get("particles/id", s.particles.id);
  {  // every column has one value per grain, and the grains are the recipe's
    const std::size_t n = s.particles.id.size();
    bool ok = n > 0;
    each_particle_column([&](const char*, const std::vector<double>& v) { ok = ok && v.size() == n; }, s.particles);
    if (!ok) throw CheckpointError(r.where() + "inconsistent particle columns");
  }
  std::vector<double> cell;
  r.get("cell/values", cell);
  if (cell.size() != 15) throw CheckpointError(r.where() + "bad cell section");
  Cell& c = s.cell;
  for (int a = 0; a < 3; ++a) {
    c.L[a] = cell[a];
    c.Ldot[a] = cell[3 + a];
    c.target_stress[a] = cell[6 + a];
    c.strain_rate[a] = cell[9 + a];
  }
  c.mass = cell[12];
  c.viscosity = cell[13];
  c.max_strain_rate = cell[14];
  std::vector<std::uint8_t> ctrl;
  r.get("cell/control", ctrl);
  if (ctrl.size() != 3 || ctrl[0] > 1 || ctrl[1] > 1 || ctrl[2] > 1)
    throw CheckpointError(r.where() + "bad cell/control section");
  for (int a = 0; a < 3; ++a) c.control[a] = AxisControl(ctrl[a]);
  ContactStore& k = s.contacts;
  const std::vector<std::string> names = r.get_json("contacts/columns").get<std::vector<std::string>>();
  if (names != k.names) {
    std::string want, got;
    for (const auto& x : k.names) want += " " + x;
    for (const auto& x : names) got += " " + x;
    throw CheckpointError(r.where() + "history columns [" + got + " ] do not match the recipe's laws [" + want +
                          " ]");
  }
  r.get("contacts/i", k.i);
  k.resize(k.i.size());
  r.get("contacts/j", k.j);
  r.get("contacts/shx", k.shx);
  r.get("contacts/shy", k.shy);
  r.get("contacts/shz", k.shz);
  r.get("contacts/state", k.state);
  const std::size_t n_grains = s.particles.size();
  const std::size_t n_pairs = k.i.size();
  auto need = [&](const char* what, std::size_t got, std::size_t want) {
    if (got != want)
      throw CheckpointError(r.where() + what + " has " + std::to_string(got) + " entries, not " +
                            std::to_string(want) + " (a damaged or foreign checkpoint)");
  };
  need("contacts/j", k.j.size(), n_pairs);
  need("contacts/shx", k.shx.size(), n_pairs);
  need("contacts/shy", k.shy.size(), n_pairs);
  need("contacts/shz", k.shz.size(), n_pairs);
  need("contacts/state", k.state.size(), n_pairs);
  for (std::size_t p = 0; p < k.size(); ++p)
    if (k.i[p] >= n_grains || k.j[p] >= n_grains || k.i[p] >= k.j[p])
      throw CheckpointError(r.where() + "contact " + std::to_string(p) + " refers to grains outside the system");
  each_pair_result([&](const char* n, const std::vector<double>& v) { r.get(std::string("contacts/") + n, mut(v)); },
                   k);
  each_pair_result([&](const char* n, const std::vector<double>& v) { need(n, v.size(), n_pairs); }, k);
  for (std::size_t col = 0; col < k.n_columns(); ++col) {
    r.get("contacts/history/" + k.names[col], k.history[col]);
    need(("contacts/history/" + k.names[col]).c_str(), k.history[col].size(), n_pairs);
  }
  NeighbourList& nl = s.neighbours;
  r.get("neighbours/ref_sx", nl.ref_sx);
  r.get("neighbours/ref_sy", nl.ref_sy);
  r.get("neighbours/ref_sz", nl.ref_sz);
  const std::size_t n_ref = nl.ref_sx.empty() ? 0 : n_grains;  // empty: the list is rebuilt first
  need("neighbours/ref_sx", nl.ref_sx.size(), n_ref);
  need("neighbours/ref_sy", nl.ref_sy.size(), n_ref);
  need("neighbours/ref_sz", nl.ref_sz.size(), n_ref);
  const json sys = r.get_json("system");
  std::vector<double> values;
  r.get("system/values", values);
  if (values.size() != 14) throw CheckpointError(r.where() + "bad system section");
  s.dt = values[0];
  s.time = values[1];
  for (int a = 0; a < 3; ++a) nl.ref_L[a] = values[3 + a];
  nl.skin = values[6];
  nl.range = values[7];
  s.step = sys.at("step").get<long>();
  s.last_sort = sys.at("last_sort").get<long>();
  nl.rebuilds_ = sys.at("neighbours").at("rebuilds").get<long>();
  nl.valid = sys.at("neighbours").at("valid").get<bool>();
  InteractionCounts n;
  const json& cn = sys.at("counts");
  n.touching = cn.at(0);
  n.distant = cn.at(1);
  n.sliding = cn.at(2);
  n.in_range = cn.at(3);
  Sym3 v{};
  for (int q = 0; q < 6; ++q) v[q] = values[8 + q];
  s.restore_results(v, n, values[2]);
  s.forces_valid = sys.at("forces_valid").get<bool>();
  if (s.energy_budget()) {
    std::vector<double> e;
    r.get("system/energy", e);
    try {
      s.restore_energy(e);
    } catch (const std::invalid_argument& x) {
      throw CheckpointError(r.where() + "bad system/energy section: " + x.what());
    }
  }
  s.rebuild_pair_indices();
}

}  // namespace

void load_system(const CheckpointReader& r, System& s) {
  try {
    load_system_sections(r, s);
  } catch (const json::exception& e) {
    throw CheckpointError(r.where() + "a JSON section (contacts/columns or system) is malformed: " + e.what());
  }
}

}  // namespace wetdem::io
