// Grain storage (structure of arrays).
#include "wetdem/particles.hpp"

#include <algorithm>
#include <cmath>

namespace wetdem {

double Particles::sphere_mass(double radius, double density) {
  return density * 4.0 / 3.0 * M_PI * radius * radius * radius;
}
double Particles::sphere_inertia(double radius, double density) {
  return 0.4 * sphere_mass(radius, density) * radius * radius;
}

void Particles::resize(std::size_t n) {
  for (auto* v : {&sx, &sy, &sz, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &mass, &inertia, &inv_mass, &inv_inertia})
    v->resize(n, 0.0);
  id.resize(n, 0);
}

std::size_t Particles::add(std::int64_t gid, double r, double density, double x, double y, double z) {
  const std::size_t k = size();
  resize(k + 1);
  id[k] = gid;
  radius[k] = r;
  mass[k] = sphere_mass(r, density);
  inertia[k] = sphere_inertia(r, density);
  inv_mass[k] = 1.0 / mass[k];
  inv_inertia[k] = 1.0 / inertia[k];
  sx[k] = x;
  sy[k] = y;
  sz[k] = z;
  return k;
}

void Particles::permute(const std::vector<std::uint32_t>& order) {
  std::vector<double> tmp(order.size());
  for (auto* v : {&sx, &sy, &sz, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius, &mass,
                  &inertia, &inv_mass, &inv_inertia}) {
    for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = (*v)[order[k]];
    v->swap(tmp);
  }
  std::vector<std::int64_t> ids(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) ids[k] = id[order[k]];
  id.swap(ids);
}

void Particles::zero_forces() {
  for (auto* v : {&fx, &fy, &fz, &tx, &ty, &tz}) std::fill(v->begin(), v->end(), 0.0);
}

}  // namespace wetdem
