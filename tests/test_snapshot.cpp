// Tests of wetdem::io snapshot writers: the files are parsed back (small XML / text scans) and
// their content compared with the input, bit for bit where the format promises it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetdem/io/files.hpp"
#include "wetdem/format.hpp"
#include "wetdem/io/snapshot.hpp"

namespace fs = std::filesystem;
using namespace wetdem::io;

namespace {

// ---------------------------------------------------------------------------------------------
// A small state that owns the arrays behind a SnapshotView.
// ---------------------------------------------------------------------------------------------
struct State {
  std::vector<double> x, y, z, r, vx, vy, vz, wx, wy, wz, fx, fy, fz;
  std::vector<std::int64_t> id;
  std::vector<int> coord;
  std::vector<std::uint32_t> ci, cj;
  std::vector<double> dx, dy, dz, fn, ftx, fty, ftz;
  std::vector<std::uint8_t> kind;
  double L[3] = {1.1e-3, 1.2e-3 / 3.0, 0.7e-3};
  double time = 1.0 / 3.0 * 1e-4;
  long step = 123456789;

  SnapshotView view() const {
    SnapshotView s;
    s.n = x.size();
    s.x = x.data(), s.y = y.data(), s.z = z.data(), s.radius = r.data();
    s.vx = vx.data(), s.vy = vy.data(), s.vz = vz.data();
    s.wx = wx.data(), s.wy = wy.data(), s.wz = wz.data();
    s.fx = fx.data(), s.fy = fy.data(), s.fz = fz.data();
    s.id = id.data(), s.coordination = coord.data();
    for (int k = 0; k < 3; ++k) s.L[k] = L[k];
    s.time = time, s.step = step;
    s.m = ci.size();
    s.ci = ci.data(), s.cj = cj.data();
    s.dx = dx.data(), s.dy = dy.data(), s.dz = dz.data();
    s.fn = fn.data(), s.ftx = ftx.data(), s.fty = fty.data(), s.ftz = ftz.data();
    s.kind = kind.data();
    return s;
  }
};

// Five grains with values that have no short decimal form, and three pairs, the last one
// crossing the periodic boundary in x (grain 3 near L, grain 4 near 0).
State make_state() {
  State st;
  const double a = 1.1e-4;
  const double xs[] = {0.1 * st.L[0], st.L[0] / 3.0, st.L[0] / 7.0 * 3.0, st.L[0] - a / 3.0,
                       a / 7.0};
  for (int i = 0; i < 5; ++i) {
    st.x.push_back(xs[i]);
    st.y.push_back(st.L[1] * (0.05 + 0.19 * i) / 1.000001);
    st.z.push_back(st.L[2] * (i + 0.5) / 5.3);
    st.r.push_back(a / 2.0 * (1.0 + i / 3.0));
    st.vx.push_back(-1.0 / (i + 3.0));
    st.vy.push_back(1e-300 * (i + 1));
    st.vz.push_back(1e300 / (i + 1.0));
    st.wx.push_back(std::sqrt(2.0) * i);
    st.wy.push_back(-std::exp(1.0 * i));
    st.wz.push_back(0.0);
    st.fx.push_back(std::acos(-1.0) * 1e-6 * i);
    st.fy.push_back(-2.5e-7);
    st.fz.push_back(1.0 / 9.0);
    st.id.push_back(1000000000000LL + 7 * i);
    st.coord.push_back(i % 3);
  }
  const std::uint32_t pairs[][2] = {{0, 1}, {1, 2}, {3, 4}};
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t i = pairs[k][0], j = pairs[k][1];
    st.ci.push_back(i);
    st.cj.push_back(j);
    double d = st.x[j] - st.x[i];
    if (d > st.L[0] / 2) d -= st.L[0];
    if (d < -st.L[0] / 2) d += st.L[0];  // minimum image: pair 2 crosses x = L
    st.dx.push_back(d);
    st.dy.push_back(st.y[j] - st.y[i]);
    st.dz.push_back(st.z[j] - st.z[i]);
    st.fn.push_back(k == 2 ? -0.3e-6 : 1e-5 / (k + 3.0));
    st.ftx.push_back(1e-7 / 3.0);
    st.fty.push_back(-2e-7 * k);
    st.ftz.push_back(5e-8);
    st.kind.push_back(k == 2 ? 1 : 0);
  }
  return st;
}

// ---------------------------------------------------------------------------------------------
// A small XML scan, enough for the files we write.
// ---------------------------------------------------------------------------------------------
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(in.is_open()) << p;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Element {
  std::map<std::string, std::string> attrs;
  std::string body;  // text between the start and end tag ("" for <a/>)
};

std::map<std::string, std::string> parse_attrs(const std::string& tag) {
  std::map<std::string, std::string> attrs;
  std::size_t pos = tag.find(' ');
  while (pos != std::string::npos) {
    const std::size_t eq = tag.find('=', pos);
    if (eq == std::string::npos) break;
    const std::size_t name_begin = tag.find_first_not_of(' ', pos);
    const std::size_t q1 = tag.find('"', eq);
    const std::size_t q2 = tag.find('"', q1 + 1);
    attrs[tag.substr(name_begin, eq - name_begin)] = tag.substr(q1 + 1, q2 - q1 - 1);
    pos = q2 + 1;
  }
  return attrs;
}

// All non-nested elements called `name`, in document order.
std::vector<Element> elements(const std::string& xml, const std::string& name) {
  std::vector<Element> out;
  for (std::size_t pos = xml.find("<" + name); pos != std::string::npos;
       pos = xml.find("<" + name, pos + 1)) {
    const char after = xml[pos + 1 + name.size()];
    if (after != ' ' && after != '>' && after != '/') continue;
    const std::size_t end = xml.find('>', pos);
    Element e;
    e.attrs = parse_attrs(xml.substr(pos, end - pos));
    if (xml[end - 1] != '/') {
      const std::size_t close = xml.find("</" + name + ">", end);
      e.body = xml.substr(end + 1, close - end - 1);
    }
    out.push_back(e);
  }
  return out;
}

// The DataArray with Name="name" (fails the test if absent).
Element array(const std::string& xml, const std::string& name) {
  for (const Element& e : elements(xml, "DataArray"))
    if (e.attrs.count("Name") && e.attrs.at("Name") == name) return e;
  ADD_FAILURE() << "no DataArray named " << name;
  return {};
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> v;
  const char* p = text.c_str();
  for (;;) {
    char* end = nullptr;
    const double d = std::strtod(p, &end);
    if (end == p) break;
    v.push_back(d);
    p = end;
  }
  return v;
}

std::vector<long long> integers(const std::string& text) {
  std::vector<long long> v;
  std::istringstream in(text);
  long long k;
  while (in >> k) v.push_back(k);
  return v;
}

// Well-formedness: one root, every start tag closed in order, after the XML declaration.
bool well_formed(const std::string& xml) {
  if (xml.rfind("<?xml", 0) != 0) return false;
  std::vector<std::string> stack;
  int roots = 0;
  for (std::size_t pos = xml.find('<'); pos != std::string::npos; pos = xml.find('<', pos + 1)) {
    const std::size_t end = xml.find('>', pos);
    if (end == std::string::npos) return false;
    const std::string tag = xml.substr(pos + 1, end - pos - 1);
    if (tag[0] == '?' || tag.rfind("!--", 0) == 0) continue;
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) return false;
      stack.pop_back();
      continue;
    }
    if (stack.empty()) ++roots;
    if (tag.back() != '/') stack.push_back(tag.substr(0, tag.find(' ')));
  }
  return stack.empty() && roots == 1;
}

// A fresh directory per test, removed afterwards.
class SnapshotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("wetdem_snapshot_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> tmp_files() const {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().extension() == ".tmp") found.push_back(e.path().string());
    return found;
  }

  fs::path dir_;
};

// ---------------------------------------------------------------------------------------------
// VTK
// ---------------------------------------------------------------------------------------------

TEST_F(SnapshotTest, GrainsVtuRoundTripsEveryArrayExactly) {
  const State st = make_state();
  write_vtk_snapshot(dir_, "lvl003", "compression", 0.5623413251903491, st.view());
  const std::string xml = slurp(dir_ / "lvl003_grains.vtu");
  ASSERT_TRUE(well_formed(xml));
  EXPECT_NE(xml.find("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
                     "byte_order=\"LittleEndian\" header_type=\"UInt64\">"),
            std::string::npos);

  const auto pieces = elements(xml, "Piece");
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].attrs.at("NumberOfPoints"), "5");
  EXPECT_EQ(pieces[0].attrs.at("NumberOfCells"), "5");

  EXPECT_EQ(numbers(array(xml, "radius").body), st.r);  // exact double equality
  const std::vector<double> pts = numbers(array(xml, "Points").body);
  ASSERT_EQ(pts.size(), 15u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(pts[3 * i], st.x[i]);
    EXPECT_EQ(pts[3 * i + 1], st.y[i]);
    EXPECT_EQ(pts[3 * i + 2], st.z[i]);
  }
  const Element vel = array(xml, "velocity");
  EXPECT_EQ(vel.attrs.at("NumberOfComponents"), "3");
  const std::vector<double> v = numbers(vel.body), w = numbers(array(xml, "angular_velocity").body),
                            f = numbers(array(xml, "force").body);
  ASSERT_EQ(v.size(), 15u);
  ASSERT_EQ(w.size(), 15u);
  ASSERT_EQ(f.size(), 15u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(v[3 * i], st.vx[i]);
    EXPECT_EQ(v[3 * i + 1], st.vy[i]);  // 1e-300: tiny but normal
    EXPECT_EQ(v[3 * i + 2], st.vz[i]);  // 1e300
    EXPECT_EQ(w[3 * i + 1], st.wy[i]);
    EXPECT_EQ(f[3 * i], st.fx[i]);
  }
  const std::vector<long long> ids = integers(array(xml, "id").body);
  ASSERT_EQ(ids.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(ids[i], st.id[i]);
  EXPECT_EQ(array(xml, "id").attrs.at("type"), "Int64");
  EXPECT_EQ(integers(array(xml, "coordination").body), (std::vector<long long>{0, 1, 2, 0, 1}));

  // One VTK_VERTEX per grain.
  EXPECT_EQ(integers(array(xml, "connectivity").body), (std::vector<long long>{0, 1, 2, 3, 4}));
  EXPECT_EQ(integers(array(xml, "offsets").body), (std::vector<long long>{1, 2, 3, 4, 5}));
  EXPECT_EQ(integers(array(xml, "types").body), (std::vector<long long>{1, 1, 1, 1, 1}));

  // FieldData: time, step, label, cell.
  EXPECT_EQ(numbers(array(xml, "TIME").body), std::vector<double>{st.time});
  EXPECT_EQ(integers(array(xml, "STEP").body), std::vector<long long>{st.step});
  EXPECT_EQ(numbers(array(xml, "LABEL").body), std::vector<double>{0.5623413251903491});
  EXPECT_EQ(numbers(array(xml, "L").body), (std::vector<double>{st.L[0], st.L[1], st.L[2]}));
  EXPECT_EQ(array(xml, "L").attrs.at("NumberOfTuples"), "1");
}

TEST_F(SnapshotTest, ContactsVtuHasLinesFromXiToXiPlusD) {
  const State st = make_state();
  write_vtk_snapshot(dir_, "s", "series", 1.0, st.view());
  const std::string xml = slurp(dir_ / "s_contacts.vtu");
  ASSERT_TRUE(well_formed(xml));

  const auto pieces = elements(xml, "Piece");
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].attrs.at("NumberOfPoints"), "6");
  EXPECT_EQ(pieces[0].attrs.at("NumberOfCells"), "3");
  EXPECT_EQ(integers(array(xml, "connectivity").body), (std::vector<long long>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(integers(array(xml, "offsets").body), (std::vector<long long>{2, 4, 6}));
  EXPECT_EQ(integers(array(xml, "types").body), (std::vector<long long>{3, 3, 3}));  // VTK_LINE

  const std::vector<double> pts = numbers(array(xml, "Points").body);
  ASSERT_EQ(pts.size(), 18u);
  for (std::size_t k = 0; k < 3; ++k) {
    const std::uint32_t i = st.ci[k];
    EXPECT_EQ(pts[6 * k + 0], st.x[i]);
    EXPECT_EQ(pts[6 * k + 1], st.y[i]);
    EXPECT_EQ(pts[6 * k + 2], st.z[i]);
    EXPECT_EQ(pts[6 * k + 3], st.x[i] + st.dx[k]);
    EXPECT_EQ(pts[6 * k + 4], st.y[i] + st.dy[k]);
    EXPECT_EQ(pts[6 * k + 5], st.z[i] + st.dz[k]);
  }
  // The third line crosses x = L: its end lies outside the box, next to grain 3.
  EXPECT_GT(pts[15], st.L[0]);
  EXPECT_NEAR(pts[15] - st.L[0], st.x[4], 1e-18);

  EXPECT_EQ(numbers(array(xml, "fn").body), st.fn);
  const std::vector<double> ft = numbers(array(xml, "ft").body);
  const std::vector<double> ftn = numbers(array(xml, "ft_norm").body);
  ASSERT_EQ(ft.size(), 9u);
  ASSERT_EQ(ftn.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(ft[3 * k], st.ftx[k]);
    EXPECT_EQ(ft[3 * k + 1], st.fty[k]);
    EXPECT_EQ(ft[3 * k + 2], st.ftz[k]);
    EXPECT_DOUBLE_EQ(ftn[k], std::hypot(st.ftx[k], st.fty[k], st.ftz[k]));
  }
  EXPECT_EQ(integers(array(xml, "kind").body), (std::vector<long long>{0, 0, 1}));
  EXPECT_EQ(array(xml, "kind").attrs.at("type"), "UInt8");
  EXPECT_EQ(integers(array(xml, "i").body), (std::vector<long long>{0, 1, 3}));
  EXPECT_EQ(integers(array(xml, "j").body), (std::vector<long long>{1, 2, 4}));
  EXPECT_EQ(integers(array(xml, "id_i").body)[2], st.id[3]);
  EXPECT_EQ(integers(array(xml, "id_j").body)[2], st.id[4]);
  EXPECT_EQ(numbers(array(xml, "L").body), (std::vector<double>{st.L[0], st.L[1], st.L[2]}));
}

TEST_F(SnapshotTest, ZeroContactsGiveAValidEmptyGrid) {
  State st = make_state();
  st.ci.clear(), st.cj.clear(), st.dx.clear(), st.dy.clear(), st.dz.clear();
  st.fn.clear(), st.ftx.clear(), st.fty.clear(), st.ftz.clear(), st.kind.clear();
  write_vtk_snapshot(dir_, "empty", "series", 0.0, st.view());
  const std::string xml = slurp(dir_ / "empty_contacts.vtu");
  ASSERT_TRUE(well_formed(xml));
  const auto pieces = elements(xml, "Piece");
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].attrs.at("NumberOfPoints"), "0");
  EXPECT_EQ(pieces[0].attrs.at("NumberOfCells"), "0");
  for (const char* name : {"Points", "connectivity", "offsets", "types", "fn", "ft", "kind"})
    EXPECT_TRUE(numbers(array(xml, name).body).empty()) << name;
  EXPECT_EQ(numbers(array(xml, "TIME").body).size(), 1u);  // field data still present
  EXPECT_EQ(elements(slurp(dir_ / "series.pvd"), "DataSet").size(), 2u);
}

TEST_F(SnapshotTest, PvdStaysValidAndReplacesRepeatedStem) {
  const State st = make_state();
  const double labels[] = {1e-3, 1.7782794100389228e-3, 3.1622776601683794e-3};
  for (int k = 0; k < 3; ++k) {
    write_vtk_snapshot(dir_, "lvl00" + std::to_string(k), "run", labels[k], st.view());
    const std::string pvd = slurp(dir_ / "run.pvd");
    ASSERT_TRUE(well_formed(pvd)) << "after call " << k << ":\n" << pvd;
    EXPECT_NE(pvd.find("<VTKFile type=\"Collection\""), std::string::npos);
    EXPECT_EQ(elements(pvd, "DataSet").size(), 2u * (k + 1));
  }
  auto sets = elements(slurp(dir_ / "run.pvd"), "DataSet");
  ASSERT_EQ(sets.size(), 6u);
  for (int k = 0; k < 3; ++k) {
    const std::string stem = "lvl00" + std::to_string(k);
    EXPECT_EQ(sets[2 * k].attrs.at("file"), stem + "_grains.vtu");
    EXPECT_EQ(sets[2 * k].attrs.at("name"), "grains");
    EXPECT_EQ(sets[2 * k + 1].attrs.at("file"), stem + "_contacts.vtu");
    EXPECT_EQ(sets[2 * k + 1].attrs.at("name"), "contacts");
    EXPECT_EQ(std::strtod(sets[2 * k].attrs.at("timestep").c_str(), nullptr), labels[k]);
    EXPECT_EQ(sets[2 * k].attrs.at("timestep"), sets[2 * k + 1].attrs.at("timestep"));
    EXPECT_TRUE(fs::exists(dir_ / sets[2 * k].attrs.at("file")));
  }

  // Same stem again with another label: entries replaced in place, not duplicated.
  write_vtk_snapshot(dir_, "lvl001", "run", 42.5, st.view());
  const std::string pvd = slurp(dir_ / "run.pvd");
  ASSERT_TRUE(well_formed(pvd));
  sets = elements(pvd, "DataSet");
  ASSERT_EQ(sets.size(), 6u);
  EXPECT_EQ(sets[2].attrs.at("file"), "lvl001_grains.vtu");
  EXPECT_EQ(sets[2].attrs.at("timestep"), "42.5");
  EXPECT_EQ(sets[3].attrs.at("timestep"), "42.5");
  EXPECT_EQ(std::strtod(sets[4].attrs.at("timestep").c_str(), nullptr), labels[2]);
  EXPECT_EQ(numbers(array(slurp(dir_ / "lvl001_grains.vtu"), "LABEL").body),
            std::vector<double>{42.5});
}

TEST_F(SnapshotTest, PvdEscapesAwkwardStems) {
  const State st = make_state();
  write_vtk_snapshot(dir_, "a&b \"c\"", "run", 1.0, st.view());
  write_vtk_snapshot(dir_, "a&b \"c\"", "run", 2.0, st.view());  // re-read with entities
  const std::string pvd = slurp(dir_ / "run.pvd");
  ASSERT_TRUE(well_formed(pvd));
  const auto sets = elements(pvd, "DataSet");
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].attrs.at("file"), "a&amp;b &quot;c&quot;_grains.vtu");
  EXPECT_TRUE(fs::exists(dir_ / "a&b \"c\"_grains.vtu"));
  EXPECT_THROW(write_vtk_snapshot(dir_, "sub/dir", "run", 1.0, st.view()), std::invalid_argument);
}

TEST_F(SnapshotTest, VtkWritesNonFiniteAndSubnormalAsReadableValues) {
  State st = make_state();
  st.vx[0] = std::numeric_limits<double>::quiet_NaN();
  st.vx[1] = -std::numeric_limits<double>::infinity();
  st.vx[2] = std::numeric_limits<double>::denorm_min();
  write_vtk_snapshot(dir_, "bad", "run", 0.0, st.view());
  const std::string xml = slurp(dir_ / "bad_grains.vtu");
  EXPECT_EQ(xml.find("nan"), std::string::npos);
  EXPECT_EQ(xml.find("inf"), std::string::npos);
  const std::vector<double> v = numbers(array(xml, "velocity").body);
  ASSERT_EQ(v.size(), 15u);
  EXPECT_EQ(v[0], std::numeric_limits<double>::max());
  EXPECT_EQ(v[3], -std::numeric_limits<double>::max());
  EXPECT_EQ(v[6], 0.0);
}

// ---------------------------------------------------------------------------------------------
// Extended XYZ
// ---------------------------------------------------------------------------------------------

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST_F(SnapshotTest, XyzHeaderAndRowsRoundTrip) {
  const State st = make_state();
  const fs::path file = dir_ / "frame.xyz";
  write_xyz_snapshot(file, st.view(),
                     {{"P_star", "0.5"}, {"branch", "load"}, {"note", "two words"}});
  const std::vector<std::string> lines = lines_of(slurp(file));
  ASSERT_EQ(lines.size(), 2u + 5u);
  EXPECT_EQ(lines[0], "5");

  const std::string& info = lines[1];
  const std::string lattice = "Lattice=\"" + wetdem::shortest(st.L[0]) + " 0 0 0 " +
                              wetdem::shortest(st.L[1]) + " 0 0 0 " + wetdem::shortest(st.L[2]) + "\"";
  EXPECT_EQ(info.rfind(lattice, 0), 0u) << info;
  EXPECT_NE(info.find("Origin=\"0 0 0\""), std::string::npos);
  EXPECT_NE(info.find("pbc=\"T T T\""), std::string::npos);
  EXPECT_NE(info.find(" Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3:omega:R:3:force:R:3:"
                      "id:I:1:n_neighb:I:1 "),
            std::string::npos);
  EXPECT_NE(info.find(" Time=" + wetdem::shortest(st.time) + " "), std::string::npos);
  EXPECT_NE(info.find(" Step=123456789 "), std::string::npos);
  EXPECT_NE(info.find(" P_star=0.5 branch=load note=\"two words\""), std::string::npos);
  // The L values parse back exactly.
  const std::vector<double> lat = numbers(info.substr(9, info.find('"', 9) - 9));
  EXPECT_EQ(lat, (std::vector<double>{st.L[0], 0, 0, 0, st.L[1], 0, 0, 0, st.L[2]}));

  for (std::size_t i = 0; i < 5; ++i) {
    std::istringstream row(lines[2 + i]);
    std::string species;
    row >> species;
    EXPECT_EQ(species, "X");
    std::vector<std::string> rest;
    for (std::string t; row >> t;) rest.push_back(t);
    ASSERT_EQ(rest.size(), 3u + 1 + 3 + 3 + 3 + 1 + 1);
    const auto num = [&](std::size_t k) { return std::strtod(rest[k].c_str(), nullptr); };
    const double expect[] = {st.x[i],  st.y[i],  st.z[i],  st.r[i],  st.vx[i], st.vy[i], st.vz[i],
                             st.wx[i], st.wy[i], st.wz[i], st.fx[i], st.fy[i], st.fz[i]};
    for (std::size_t k = 0; k < 13; ++k)
      EXPECT_EQ(num(k), expect[k]) << "row " << i << " col " << k;
    EXPECT_EQ(std::stoll(rest[13]), st.id[i]);
    EXPECT_EQ(std::stoi(rest[14]), st.coord[i]);
  }
}

TEST_F(SnapshotTest, XyzLeavesOutMissingArrays) {
  const State st = make_state();
  SnapshotView s;
  s.n = st.x.size();
  s.x = st.x.data(), s.y = st.y.data(), s.z = st.z.data(), s.radius = st.r.data();
  s.L[0] = s.L[1] = s.L[2] = 2.0;
  const fs::path file = dir_ / "minimal.xyz";
  write_xyz_snapshot(file, s);
  const std::vector<std::string> lines = lines_of(slurp(file));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[1],
            "Lattice=\"2 0 0 0 2 0 0 0 2\" Origin=\"0 0 0\" pbc=\"T T T\" "
            "Properties=species:S:1:pos:R:3:radius:R:1 Time=0 Step=0");
  EXPECT_EQ(lines[2], "X " + wetdem::shortest(st.x[0]) + " " + wetdem::shortest(st.y[0]) + " " +
                          wetdem::shortest(st.z[0]) + " " + wetdem::shortest(st.r[0]));
}

TEST_F(SnapshotTest, XyzRejectsBadInfoBeforeTouchingTheFile) {
  const State st = make_state();
  const fs::path file = dir_ / "f.xyz";
  EXPECT_THROW(write_xyz_snapshot(file, st.view(), {{"bad key", "1"}}), std::invalid_argument);
  EXPECT_THROW(write_xyz_snapshot(file, st.view(), {{"Time", "1"}}), std::invalid_argument);
  EXPECT_THROW(write_xyz_snapshot(file, st.view(), {{"k", "say \"hi\""}}), std::invalid_argument);
  EXPECT_THROW(write_xyz_snapshot(file, st.view(), {{"k", "1"}, {"K", "2"}}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(tmp_files().empty());
}

// ---------------------------------------------------------------------------------------------
// Atomic writing and errors
// ---------------------------------------------------------------------------------------------

TEST_F(SnapshotTest, NoTemporaryFileIsLeftAndRewritesReplaceContent) {
  State st = make_state();
  write_vtk_snapshot(dir_, "a", "run", 0.0, st.view());
  write_vtk_snapshot(dir_, "a", "run", 1.0, st.view());
  write_xyz_snapshot(dir_ / "a.xyz", st.view());
  st.r[0] = 0.125;
  write_xyz_snapshot(dir_ / "a.xyz", st.view());
  EXPECT_TRUE(tmp_files().empty());
  const std::vector<std::string> lines = lines_of(slurp(dir_ / "a.xyz"));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_NE(lines[2].find(" 0.125 "), std::string::npos);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) (void)e, ++files;
  EXPECT_EQ(files, 4u);  // a_grains.vtu, a_contacts.vtu, run.pvd, a.xyz
}

TEST_F(SnapshotTest, MissingDirectoryThrowsNamingThePath) {
  const State st = make_state();
  const fs::path missing = dir_ / "does_not_exist";
  try {
    write_vtk_snapshot(missing, "a", "run", 0.0, st.view());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos)
        << e.what();
  }
  try {
    write_xyz_snapshot(missing / "a.xyz", st.view());
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((missing / "a.xyz").string()), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(missing));
}

TEST_F(SnapshotTest, AbandonedWriterKeepsTheOldFile) {
  const fs::path file = dir_ / "state.txt";
  write_file_atomic(file, "old content\n");
  {
    AtomicFileWriter w(file);
    w.write("new, half written");
    EXPECT_TRUE(fs::exists(w.temp_path()));
    // destroyed without commit(), as when an exception unwinds a writer
  }
  EXPECT_EQ(slurp(file), "old content\n");
  EXPECT_TRUE(tmp_files().empty());
}

TEST_F(SnapshotTest, FailedRenameThrowsAndCleansUp) {
  const fs::path target = dir_ / "occupied";
  fs::create_directories(target / "child");  // a non-empty directory cannot be replaced
  EXPECT_THROW(write_file_atomic(target, "x"), std::runtime_error);
  EXPECT_TRUE(tmp_files().empty());
  EXPECT_TRUE(fs::is_directory(target));
}

TEST_F(SnapshotTest, InconsistentViewsAreRejected) {
  State st = make_state();
  SnapshotView s = st.view();
  s.cj = nullptr;
  EXPECT_THROW(write_vtk_snapshot(dir_, "a", "run", 0, s), std::invalid_argument);
  st.cj[1] = 5;  // == n
  EXPECT_THROW(write_xyz_snapshot(dir_ / "a.xyz", st.view()), std::invalid_argument);
  st = make_state();
  s = st.view();
  s.vy = nullptr;  // partial vector
  EXPECT_THROW(validate_snapshot(s), std::invalid_argument);
  s = st.view();
  s.L[2] = 0;
  EXPECT_THROW(validate_snapshot(s), std::invalid_argument);
  EXPECT_THROW(write_vtk_snapshot(dir_, "a", "run", std::nan(""), st.view()),
               std::invalid_argument);
  EXPECT_TRUE(tmp_files().empty());
  EXPECT_FALSE(fs::exists(dir_ / "run.pvd"));
}

TEST(FormatDouble, IsShortestRoundTrip) {
  EXPECT_EQ(wetdem::shortest(0.1), "0.1");
  EXPECT_EQ(wetdem::shortest(2.0), "2");
  const double third = 1.0 / 3.0;
  EXPECT_EQ(std::strtod(wetdem::shortest(third).c_str(), nullptr), third);
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(std::strtod(wetdem::shortest(tiny).c_str(), nullptr), tiny);
}

}  // namespace
