#include "clusters.hpp"

#include <numeric>
#include <vector>

namespace wetdem::protocols {

ClusterStats cluster_stats(const System& s) {
  const std::size_t n = s.particles.size();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const ContactStore& c = s.contacts;
  for (std::size_t p = 0; p < c.size(); ++p) {
    const std::uint8_t f = c.state[p];
    if (!(f & kInRange) || !(f & (kTouching | kDistant))) continue;
    const std::uint32_t a = find(c.i[p]), b = find(c.j[p]);
    if (a != b) parent[a < b ? b : a] = a < b ? a : b;
  }
  std::vector<std::size_t> size(n, 0);
  ClusterStats st;
  for (std::size_t k = 0; k < n; ++k) ++size[find(static_cast<std::uint32_t>(k))];
  for (std::size_t k = 0; k < n; ++k)
    if (size[k]) {
      ++st.clusters;
      st.largest = std::max(st.largest, size[k]);
    }
  return st;
}

}  // namespace wetdem::protocols
