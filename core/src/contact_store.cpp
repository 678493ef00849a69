// The contact store: sorted pairs, history columns, O(N) merge on rebuild.
#include "wetdem/contact_store.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace wetdem {

std::size_t ContactStore::add_column(const std::string& name) {
  if (column(name) >= 0) throw std::logic_error("history column '" + name + "' declared twice");
  names.push_back(name);
  history.emplace_back(size(), 0.0);
  return history.size() - 1;
}

long ContactStore::column(const std::string& name) const {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return static_cast<long>(c);
  return -1;
}

void ContactStore::resize(std::size_t n) {
  i.resize(n);
  j.resize(n);
  shx.resize(n);
  shy.resize(n);
  shz.resize(n);
  for (auto& h : history) h.resize(n, 0.0);
  state.resize(n, 0);
  for (auto* v : {&fx, &fy, &fz, &fn, &tix, &tiy, &tiz, &tjx, &tjy, &tjz}) v->resize(n, 0.0);
}

void ContactStore::clear() { resize(0); }

std::size_t ContactStore::merge_from(const std::vector<std::uint32_t>& ni, const std::vector<std::uint32_t>& nj,
                                     const std::vector<std::int8_t>& nsx, const std::vector<std::int8_t>& nsy,
                                     const std::vector<std::int8_t>& nsz) {
  const std::size_t n_new = ni.size();
  const std::size_t n_old = size();
  // New history columns and state, filled by walking both sorted lists once.
  std::vector<std::vector<double>> h_new(history.size());
  for (auto& h : h_new) h.assign(n_new, 0.0);
  std::vector<std::uint8_t> state_new(n_new, 0);
  std::size_t carried = 0;
  std::size_t o = 0;
  for (std::size_t p = 0; p < n_new; ++p) {
    const std::uint64_t key = (std::uint64_t(ni[p]) << 32) | nj[p];
    while (o < n_old && ((std::uint64_t(i[o]) << 32) | j[o]) < key) ++o;
    if (o < n_old && i[o] == ni[p] && j[o] == nj[p]) {
      for (std::size_t c = 0; c < history.size(); ++c) h_new[c][p] = history[c][o];
      state_new[p] = state[o];
      ++carried;
      ++o;
    }
  }
  i = ni;
  j = nj;
  shx = nsx;
  shy = nsy;
  shz = nsz;
  history.swap(h_new);
  state.swap(state_new);
  for (auto* v : {&fx, &fy, &fz, &fn, &tix, &tiy, &tiz, &tjx, &tjy, &tjz}) v->assign(n_new, 0.0);
  return carried;
}

}  // namespace wetdem

namespace wetdem {

void ContactStore::renumber(const std::vector<std::uint32_t>& new_index, const std::vector<bool>& odd) {
  const std::size_t m = size();
  for (std::size_t p = 0; p < m; ++p) {
    std::uint32_t a = new_index[i[p]], b = new_index[j[p]];
    if (a > b) {
      std::swap(a, b);
      shx[p] = static_cast<std::int8_t>(-shx[p]);
      shy[p] = static_cast<std::int8_t>(-shy[p]);
      shz[p] = static_cast<std::int8_t>(-shz[p]);
      for (std::size_t c = 0; c < history.size(); ++c)
        if (odd[c]) history[c][p] = -history[c][p];
      // per-pair results are recomputed by the next force evaluation
    }
    i[p] = a;
    j[p] = b;
  }
  std::vector<std::uint32_t> order(m);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t u, std::uint32_t v) {
    return i[u] != i[v] ? i[u] < i[v] : j[u] < j[v];
  });
  auto apply = [&](auto& v) {
    auto tmp = v;
    for (std::size_t p = 0; p < m; ++p) tmp[p] = v[order[p]];
    v.swap(tmp);
  };
  apply(i);
  apply(j);
  apply(shx);
  apply(shy);
  apply(shz);
  apply(state);
  for (auto& h : history) apply(h);
  for (auto* v : {&fx, &fy, &fz, &fn, &tix, &tiy, &tiz, &tjx, &tjy, &tjz}) apply(*v);
}

}  // namespace wetdem
