// Recursive removal of rattlers (see rattlers.hpp).
#include "rattlers.hpp"

#include <cstdint>

namespace wetdem::protocols {

double Backbone::z_star() const {
  const std::size_t n = rattler.size() - rattlers;
  return n ? 2.0 * static_cast<double>(contacts) / static_cast<double>(n) : 0.0;
}

double Backbone::rattler_fraction() const {
  return rattler.empty() ? 0.0 : static_cast<double>(rattlers) / static_cast<double>(rattler.size());
}

int default_min_contacts(const System& s) {
  for (const LawSlot& l : s.laws())
    if (l.law->roles() & kRoleTangential) return 2;
  return 4;
}

Backbone find_backbone(const System& s, int min_contacts) {
  const std::size_t n = s.particles.size();
  const ContactStore& c = s.contacts;
  // contacts of each grain, as a CSR list of neighbours
  std::vector<std::uint32_t> start(n + 1, 0);
  auto touching = [&](std::size_t p) { return (c.state[p] & kInRange) && (c.state[p] & kTouching); };
  for (std::size_t p = 0; p < c.size(); ++p)
    if (touching(p)) {
      ++start[c.i[p] + 1];
      ++start[c.j[p] + 1];
    }
  for (std::size_t k = 0; k < n; ++k) start[k + 1] += start[k];
  std::vector<std::uint32_t> nb(start[n]), fill(start.begin(), start.end() - 1);
  for (std::size_t p = 0; p < c.size(); ++p)
    if (touching(p)) {
      nb[fill[c.i[p]]++] = c.j[p];
      nb[fill[c.j[p]]++] = c.i[p];
    }
  Backbone b;
  b.rattler.assign(n, 0);
  std::vector<int> degree(n);
  std::vector<std::uint32_t> queue;
  for (std::size_t k = 0; k < n; ++k) {
    degree[k] = static_cast<int>(start[k + 1] - start[k]);
    if (degree[k] < min_contacts) {
      b.rattler[k] = 1;
      queue.push_back(static_cast<std::uint32_t>(k));
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q)
    for (std::uint32_t e = start[queue[q]]; e < start[queue[q] + 1]; ++e) {
      const std::uint32_t m = nb[e];
      if (!b.rattler[m] && --degree[m] < min_contacts) {
        b.rattler[m] = 1;
        queue.push_back(m);
      }
    }
  b.rattlers = queue.size();
  std::size_t ends = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (!b.rattler[k]) ends += static_cast<std::size_t>(degree[k]);
  b.contacts = ends / 2;
  return b;
}

}  // namespace wetdem::protocols
