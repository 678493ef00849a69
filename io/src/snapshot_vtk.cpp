// ParaView output (VTK XML UnstructuredGrid + .pvd collection) and the validation of a
// SnapshotView shared by the writers.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "wetdem/format.hpp"
#include "wetdem/io/files.hpp"
#include "wetdem/io/snapshot.hpp"

namespace wetdem::io {


namespace {

[[noreturn]] void invalid(const std::string& what) {
  throw std::invalid_argument("wetdem::io: invalid SnapshotView: " + what);
}

// A vector quantity is given as all three component arrays or none.
void check_triple(const void* a, const void* b, const void* c, const char* name) {
  const int given = (a != nullptr) + (b != nullptr) + (c != nullptr);
  if (given != 0 && given != 3) invalid(std::string(name) + " has only some components");
}

}  // namespace

void validate_snapshot(const SnapshotView& s) {
  for (int k = 0; k < 3; ++k)
    if (!(std::isfinite(s.L[k]) && s.L[k] > 0))
      invalid("cell edge L[" + std::to_string(k) + "] = " + shortest(s.L[k]) +
              " is not positive and finite");
  if (s.n > 0 && (!s.x || !s.y || !s.z || !s.radius))
    invalid("n > 0 but x, y, z or radius is null");
  check_triple(s.vx, s.vy, s.vz, "velocity (vx, vy, vz)");
  check_triple(s.wx, s.wy, s.wz, "angular velocity (wx, wy, wz)");
  check_triple(s.fx, s.fy, s.fz, "force (fx, fy, fz)");
  check_triple(s.ftx, s.fty, s.ftz, "tangential force (ftx, fty, ftz)");
  if (s.m == 0) return;
  if (!s.ci || !s.cj || !s.dx || !s.dy || !s.dz) invalid("m > 0 but ci, cj, dx, dy or dz is null");
  for (std::size_t k = 0; k < s.m; ++k)
    if (s.ci[k] >= s.n || s.cj[k] >= s.n)
      invalid("pair " + std::to_string(k) + " (" + std::to_string(s.ci[k]) + ", " +
              std::to_string(s.cj[k]) + ") refers to a grain >= n = " + std::to_string(s.n));
}

// ============================================================================================
// VTK XML writer
// ============================================================================================
namespace {

// VTK's ASCII reader parses with `istream >> double`, which fails on nan/inf and on
// subnormals (ERANGE); map those to values it can read (documented in snapshot.hpp).
double vtk_readable(double v) {
  constexpr double kMax = std::numeric_limits<double>::max();
  if (std::isnan(v)) return kMax;
  if (std::isinf(v)) return v > 0 ? kMax : -kMax;
  if (std::fpclassify(v) == FP_SUBNORMAL) return std::copysign(0.0, v);
  return v;
}

void append_double(std::string& out, double v) { out += shortest(vtk_readable(v)); }

template <class Int>
void append_int(std::string& out, Int v) {
  char buf[24];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

void append_vec3(std::string& out, double a, double b, double c) {
  append_double(out, a);
  out += ' ';
  append_double(out, b);
  out += ' ';
  append_double(out, c);
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

// Describes one <DataArray>; its values are produced tuple by tuple by an emitter.
struct ArrayHeader {
  std::string_view type;  // VTK type name: Float64, Int64, Int32, UInt32, UInt8
  std::string_view name;  // empty: no Name attribute
  int components = 1;
  bool field_data = false;  // FieldData arrays also carry NumberOfTuples
};

// Streams one ASCII <DataArray> of `count` tuples, one tuple per line;
// emit(i, out) appends the components of tuple i separated by spaces.
template <class Emit>
void write_array(AtomicFileWriter& f, int indent, const ArrayHeader& h, std::size_t count,
                 Emit emit) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  std::string text = pad + "<DataArray type=\"" + std::string(h.type) + "\"";
  if (!h.name.empty()) text += " Name=\"" + xml_escape(h.name) + "\"";
  if (h.components != 1) text += " NumberOfComponents=\"" + std::to_string(h.components) + "\"";
  if (h.field_data) text += " NumberOfTuples=\"" + std::to_string(count) + "\"";
  text += " format=\"ascii\">\n";
  for (std::size_t i = 0; i < count; ++i) {
    text += pad;
    text += "  ";
    emit(i, text);
    text += '\n';
    if (text.size() >= (std::size_t{1} << 16)) {
      f.write(text);
      text.clear();
    }
  }
  text += pad + "</DataArray>\n";
  f.write(text);
}

// Emitters for the common cases.
auto scalars(const double* a) {
  return [a](std::size_t i, std::string& out) { append_double(out, a[i]); };
}
auto vectors(const double* a, const double* b, const double* c) {
  return [a, b, c](std::size_t i, std::string& out) { append_vec3(out, a[i], b[i], c[i]); };
}
template <class Int>
auto integers(const Int* a) {
  return [a](std::size_t i, std::string& out) { append_int(out, a[i]); };
}

// XML declaration, root element and the FieldData block shared by both .vtu files.
void write_vtu_preamble(AtomicFileWriter& f, const SnapshotView& s, double label) {
  f.write(
      "<?xml version=\"1.0\"?>\n"
      "<!-- written by wetdem::io::write_vtk_snapshot -->\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <UnstructuredGrid>\n"
      "    <FieldData>\n");
  const double time = s.time;
  const long long step = s.step;
  write_array(f, 6, {"Float64", "TIME", 1, true}, 1,
              [&](std::size_t, std::string& out) { append_double(out, time); });
  write_array(f, 6, {"Int64", "STEP", 1, true}, 1,
              [&](std::size_t, std::string& out) { append_int(out, step); });
  write_array(f, 6, {"Float64", "LABEL", 1, true}, 1,
              [&](std::size_t, std::string& out) { append_double(out, label); });
  write_array(f, 6, {"Float64", "L", 3, true}, 1,
              [&](std::size_t, std::string& out) { append_vec3(out, s.L[0], s.L[1], s.L[2]); });
  f.write("    </FieldData>\n");
}

void write_vtu_closing(AtomicFileWriter& f) {
  f.write(
      "    </Piece>\n"
      "  </UnstructuredGrid>\n"
      "</VTKFile>\n");
}

// <Cells> block for `cells` cells of `nodes` consecutive points each and VTK type `type`.
void write_cells(AtomicFileWriter& f, std::size_t cells, int nodes, int type) {
  const auto per_cell = static_cast<std::int64_t>(nodes);
  f.write("      <Cells>\n");
  write_array(f, 8, {"Int64", "connectivity"}, cells, [&](std::size_t c, std::string& out) {
    for (std::int64_t k = 0; k < per_cell; ++k) {
      if (k > 0) out += ' ';
      append_int(out, static_cast<std::int64_t>(c) * per_cell + k);
    }
  });
  write_array(f, 8, {"Int64", "offsets"}, cells, [&](std::size_t c, std::string& out) {
    append_int(out, (static_cast<std::int64_t>(c) + 1) * per_cell);
  });
  write_array(f, 8, {"UInt8", "types"}, cells,
              [&](std::size_t, std::string& out) { append_int(out, type); });
  f.write("      </Cells>\n");
}

constexpr int kVtkVertex = 1;
constexpr int kVtkLine = 3;

// <stem>_grains.vtu: one point (and one VTK_VERTEX cell) per grain.
void write_grains_vtu(const std::filesystem::path& file, const SnapshotView& s, double label) {
  AtomicFileWriter f(file);
  write_vtu_preamble(f, s, label);
  const std::string n = std::to_string(s.n);
  f.write("    <Piece NumberOfPoints=\"" + n + "\" NumberOfCells=\"" + n + "\">\n");
  f.write(std::string("      <PointData Scalars=\"radius\"") +
          (s.vx ? " Vectors=\"velocity\"" : "") + ">\n");
  write_array(f, 8, {"Float64", "radius"}, s.n, scalars(s.radius));
  if (s.vx) write_array(f, 8, {"Float64", "velocity", 3}, s.n, vectors(s.vx, s.vy, s.vz));
  if (s.wx) write_array(f, 8, {"Float64", "angular_velocity", 3}, s.n, vectors(s.wx, s.wy, s.wz));
  if (s.fx) write_array(f, 8, {"Float64", "force", 3}, s.n, vectors(s.fx, s.fy, s.fz));
  if (s.id) write_array(f, 8, {"Int64", "id"}, s.n, integers(s.id));
  if (s.coordination) write_array(f, 8, {"Int32", "coordination"}, s.n, integers(s.coordination));
  f.write("      </PointData>\n      <Points>\n");
  write_array(f, 8, {"Float64", "Points", 3}, s.n, vectors(s.x, s.y, s.z));
  f.write("      </Points>\n");
  write_cells(f, s.n, 1, kVtkVertex);
  write_vtu_closing(f);
  f.commit();
}

// <stem>_contacts.vtu: one VTK_LINE per interaction, from x_i to x_i + d (points 2k, 2k+1).
void write_contacts_vtu(const std::filesystem::path& file, const SnapshotView& s, double label) {
  AtomicFileWriter f(file);
  write_vtu_preamble(f, s, label);
  f.write("    <Piece NumberOfPoints=\"" + std::to_string(2 * s.m) + "\" NumberOfCells=\"" +
          std::to_string(s.m) + "\">\n");
  std::string cell_data = "      <CellData";
  if (s.fn) cell_data += " Scalars=\"fn\"";
  if (s.ftx) cell_data += " Vectors=\"ft\"";
  f.write(cell_data + ">\n");
  if (s.fn) write_array(f, 8, {"Float64", "fn"}, s.m, scalars(s.fn));
  if (s.ftx) {
    write_array(f, 8, {"Float64", "ft", 3}, s.m, vectors(s.ftx, s.fty, s.ftz));
    write_array(f, 8, {"Float64", "ft_norm"}, s.m, [&](std::size_t k, std::string& out) {
      append_double(out,
                    std::sqrt(s.ftx[k] * s.ftx[k] + s.fty[k] * s.fty[k] + s.ftz[k] * s.ftz[k]));
    });
  }
  if (s.kind)
    write_array(f, 8, {"UInt8", "kind"}, s.m, [&](std::size_t k, std::string& out) {
      append_int(out, static_cast<unsigned>(s.kind[k]));
    });
  write_array(f, 8, {"UInt32", "i"}, s.m, integers(s.ci));
  write_array(f, 8, {"UInt32", "j"}, s.m, integers(s.cj));
  if (s.id) {
    write_array(f, 8, {"Int64", "id_i"}, s.m,
                [&](std::size_t k, std::string& out) { append_int(out, s.id[s.ci[k]]); });
    write_array(f, 8, {"Int64", "id_j"}, s.m,
                [&](std::size_t k, std::string& out) { append_int(out, s.id[s.cj[k]]); });
  }
  f.write("      </CellData>\n      <Points>\n");
  write_array(f, 8, {"Float64", "Points", 3}, 2 * s.m, [&](std::size_t p, std::string& out) {
    const std::size_t k = p / 2;
    const std::uint32_t i = s.ci[k];
    if (p % 2 == 0)
      append_vec3(out, s.x[i], s.y[i], s.z[i]);
    else
      append_vec3(out, s.x[i] + s.dx[k], s.y[i] + s.dy[k], s.z[i] + s.dz[k]);
  });
  f.write("      </Points>\n");
  write_cells(f, s.m, 2, kVtkLine);
  write_vtu_closing(f);
  f.commit();
}

// ============================================================================================
// .pvd collection
// ============================================================================================

// One <DataSet> element of a ParaView collection.
struct PvdEntry {
  std::string timestep, part, name, file;
};

std::string xml_unescape(std::string_view text) {
  static const std::pair<std::string_view, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    bool replaced = false;
    if (text[i] == '&') {
      for (const auto& [entity, ch] : kEntities) {
        if (text.substr(i, entity.size()) == entity) {
          out += ch;
          i += entity.size();
          replaced = true;
          break;
        }
      }
    }
    if (!replaced) out += text[i++];
  }
  return out;
}

// Value of attribute `key` in the text of one start tag ("<DataSet a=\"1\" ..."), "" if absent.
std::string attribute(std::string_view tag, std::string_view key) {
  constexpr std::string_view kSpace = " \t\r\n";
  std::size_t pos = tag.find_first_of(kSpace);  // skip the element name
  while (pos != std::string_view::npos) {
    pos = tag.find_first_not_of(kSpace, pos);
    const std::size_t eq = pos == std::string_view::npos ? pos : tag.find('=', pos);
    if (eq == std::string_view::npos) break;
    std::string_view name = tag.substr(pos, eq - pos);
    name = name.substr(0, name.find_last_not_of(kSpace) + 1);
    const std::size_t first_quote = tag.find_first_of("\"'", eq + 1);
    if (first_quote == std::string_view::npos) break;
    const std::size_t last_quote = tag.find(tag[first_quote], first_quote + 1);
    if (last_quote == std::string_view::npos) break;
    if (name == key) return xml_unescape(tag.substr(first_quote + 1, last_quote - first_quote - 1));
    pos = last_quote + 1;
  }
  return {};
}

// Entries of an existing collection written by write_pvd (none if the file does not exist).
// Attributes other than timestep/part/name/file are not preserved.
std::vector<PvdEntry> read_pvd(const std::filesystem::path& pvd) {
  std::vector<PvdEntry> entries;
  std::error_code ec;
  if (!std::filesystem::exists(pvd, ec)) return entries;
  const std::string xml = read_file(pvd);
  if (xml.find("<Collection") == std::string::npos)
    throw std::runtime_error("wetdem::io: '" + pvd.string() + "'" +
                             " exists but is not a ParaView collection; not overwriting it");
  for (std::size_t pos = xml.find("<DataSet"); pos != std::string::npos;
       pos = xml.find("<DataSet", pos)) {
    const std::size_t end = xml.find('>', pos);
    if (end == std::string::npos) break;
    const std::string_view tag(xml.data() + pos, end - pos);
    entries.push_back({attribute(tag, "timestep"), attribute(tag, "part"), attribute(tag, "name"),
                       attribute(tag, "file")});
    pos = end;
  }
  return entries;
}

void write_pvd(const std::filesystem::path& pvd, const std::vector<PvdEntry>& entries) {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const PvdEntry& e : entries)
    xml += "    <DataSet timestep=\"" + xml_escape(e.timestep) + "\" group=\"\" part=\"" +
           xml_escape(e.part) + "\" name=\"" + xml_escape(e.name) + "\" file=\"" +
           xml_escape(e.file) + "\"/>\n";
  xml += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(pvd, xml);
}

// Replaces the entry for the same file in place, or appends it.
void upsert(std::vector<PvdEntry>& entries, PvdEntry entry) {
  for (PvdEntry& e : entries) {
    if (e.file == entry.file) {
      e = std::move(entry);
      return;
    }
  }
  entries.push_back(std::move(entry));
}

// Stems and series names become file names inside DIR: no separators, no control characters.
void check_file_name(const std::string& name, const char* what) {
  if (name.empty() || name == "." || name == "..")
    throw std::invalid_argument(std::string("wetdem::io: empty or invalid ") + what + " '" + name +
                                "'");
  for (unsigned char ch : name)
    if (ch == '/' || ch == '\\' || ch < 0x20)
      throw std::invalid_argument(std::string("wetdem::io: ") + what + " '" + name +
                                  "' must be a plain file name");
}

}  // namespace

void write_vtk_snapshot(const std::filesystem::path& dir, const std::string& stem,
                        const std::string& series, double label_value, const SnapshotView& s) {
  check_file_name(stem, "stem");
  check_file_name(series, "series");
  if (!std::isfinite(label_value))
    throw std::invalid_argument("wetdem::io: label_value must be finite");
  validate_snapshot(s);

  const std::string grains = stem + "_grains.vtu";
  const std::string contacts = stem + "_contacts.vtu";
  // Data files first, so the collection never lists a file that does not exist yet.
  write_grains_vtu(dir / grains, s, label_value);
  write_contacts_vtu(dir / contacts, s, label_value);

  const std::filesystem::path pvd = dir / (series + ".pvd");
  std::vector<PvdEntry> entries = read_pvd(pvd);
  const std::string timestep = shortest(label_value);
  upsert(entries, {timestep, "0", "grains", grains});
  upsert(entries, {timestep, "1", "contacts", contacts});
  write_pvd(pvd, entries);
}

}  // namespace wetdem::io
