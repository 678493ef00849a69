// OVITO output: one extended-XYZ frame per file (see snapshot.hpp for the exact layout).
#include <cctype>
#include <charconv>
#include <functional>
#include <stdexcept>

#include "wetdem/format.hpp"
#include "wetdem/io/files.hpp"
#include "wetdem/io/snapshot.hpp"

namespace wetdem::io {
namespace {

void append_double(std::string& out, double v) { out += shortest(v); }

template <class Int>
void append_int(std::string& out, Int v) {
  char buf[24];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

// One per-grain property: its extended-XYZ name, type letter (R real, I integer), number of
// columns, and how to append grain i's values (space separated) to a row.
struct Column {
  const char* name;
  char type;
  int width;
  std::function<void(std::size_t, std::string&)> emit;
};

Column real_column(const char* name, const double* a) {
  return {name, 'R', 1, [a](std::size_t i, std::string& out) { append_double(out, a[i]); }};
}

Column real3_column(const char* name, const double* a, const double* b, const double* c) {
  return {name, 'R', 3, [a, b, c](std::size_t i, std::string& out) {
            append_double(out, a[i]);
            out += ' ';
            append_double(out, b[i]);
            out += ' ';
            append_double(out, c[i]);
          }};
}

template <class Int>
Column int_column(const char* name, const Int* a) {
  return {name, 'I', 1, [a](std::size_t i, std::string& out) { append_int(out, a[i]); }};
}

// The columns present in `s`, after the leading species column. Names follow the QUIP/OVITO
// convention so OVITO maps them to its standard particle properties.
std::vector<Column> columns_of(const SnapshotView& s) {
  std::vector<Column> cols;
  cols.push_back(real3_column("pos", s.x, s.y, s.z));
  cols.push_back(real_column("radius", s.radius));
  if (s.vx) cols.push_back(real3_column("velo", s.vx, s.vy, s.vz));
  if (s.wx) cols.push_back(real3_column("omega", s.wx, s.wy, s.wz));
  if (s.fx) cols.push_back(real3_column("force", s.fx, s.fy, s.fz));
  if (s.id) cols.push_back(int_column("id", s.id));
  if (s.coordination) cols.push_back(int_column("n_neighb", s.coordination));
  return cols;
}

std::string properties_value(const std::vector<Column>& cols) {
  std::string p = "species:S:1";
  for (const Column& c : cols) {
    p += ':';
    p += c.name;
    p += ':';
    p += c.type;
    p += ':';
    p += std::to_string(c.width);
  }
  return p;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

[[noreturn]] void bad_info(const std::string& key, const std::string& why) {
  throw std::invalid_argument("wetdem::io: extended XYZ info key '" + key + "': " + why);
}

// Appends " key=value" (value quoted when needed), after checking that OVITO and ASE can
// parse it back: their parsers know no escapes, so quotes and newlines are refused.
void append_info(std::string& line, const std::string& key, const std::string& value) {
  static const char* const kReserved[] = {"Lattice", "Origin", "pbc", "Properties", "Time", "Step"};
  if (key.empty()) bad_info(key, "empty key");
  for (unsigned char ch : key)
    if (std::isspace(ch) || ch == '=' || ch == '"' || ch < 0x20)
      bad_info(key, "keys may not contain whitespace, '=' or '\"'");
  for (const char* r : kReserved)
    if (iequals(key, r)) bad_info(key, "reserved key");
  bool needs_quotes = value.empty();
  for (unsigned char ch : value) {
    if (ch == '"' || ch == '\n' || ch == '\r')
      bad_info(key, "values may not contain '\"' or newlines");
    if (std::isspace(ch)) needs_quotes = true;
  }
  line += ' ';
  line += key;
  line += '=';
  if (needs_quotes) line += '"';
  line += value;
  if (needs_quotes) line += '"';
}

// Line 2 of the frame: cell, boundary conditions, column layout, time and the caller's info.
std::string comment_line(const SnapshotView& s, const std::vector<Column>& cols,
                         const std::vector<std::pair<std::string, std::string>>& extra) {
  std::string line = "Lattice=\"" + shortest(s.L[0]) + " 0 0 0 " + shortest(s.L[1]) +
                     " 0 0 0 " + shortest(s.L[2]) + "\" Origin=\"0 0 0\" pbc=\"T T T\"";
  line += " Properties=" + properties_value(cols);
  line += " Time=" + shortest(s.time);
  line += " Step=" + std::to_string(s.step);
  for (std::size_t k = 0; k < extra.size(); ++k) {
    for (std::size_t j = 0; j < k; ++j)
      if (iequals(extra[j].first, extra[k].first)) bad_info(extra[k].first, "given twice");
    append_info(line, extra[k].first, extra[k].second);
  }
  return line + '\n';
}

}  // namespace

void write_xyz_snapshot(const std::filesystem::path& file, const SnapshotView& s,
                        const std::vector<std::pair<std::string, std::string>>& extra_info) {
  validate_snapshot(s);
  const std::vector<Column> cols = columns_of(s);
  // Build the header first: a bad info key throws before any file is touched.
  const std::string header = std::to_string(s.n) + '\n' + comment_line(s, cols, extra_info);

  AtomicFileWriter out(file);
  out.write(header);
  std::string row;
  for (std::size_t i = 0; i < s.n; ++i) {
    row.clear();
    row += 'X';  // species: one grain type; "X" (dummy atom, Z = 0) also satisfies ASE
    for (const Column& c : cols) {
      row += ' ';
      c.emit(i, row);
    }
    row += '\n';
    out.write(row);
  }
  out.commit();
}

}  // namespace wetdem::io
