// wetdem/contact_store.hpp — the pairs the kernel knows about, with history.
//
// The store is the Verlet list: every pair (i, j), i < j, whose centres were
// closer than R_i + R_j + range + skin at the last neighbour rebuild, kept
// sorted by (i, j).  Each pair carries
//   * the periodic image shift of j relative to i (valid until the next rebuild),
//   * named history columns declared by the laws (double precision, zero for a
//     new pair), carried across rebuilds by an O(N) merge of the sorted lists,
//   * the results of the force evaluation (force on j, normal force,
//     torques, flags), for outputs and statistics: the flags always of the
//     last one; the forces and torques of the last one if it was made with
//     System::store_pair_forces, else unspecified (a mix of zeros and older
//     values) until the next one made with it — the protocols ask for them
//     on the steps they look at.  The kernel sums the grains' forces
//     without them.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace wetdem {

class ContactStore {
 public:
  std::size_t size() const { return i.size(); }

  /// Adds a history column (before any pair exists); returns its index.
  std::size_t add_column(const std::string& name);
  /// Index of a history column, or -1.
  long column(const std::string& name) const;
  std::size_t n_columns() const { return history.size(); }
  const std::vector<std::string>& column_names() const { return names; }

  /// Replaces the pairs by `next` (sorted by (i, j), unique), carrying the
  /// history of pairs present in both, in one merge pass.  Returns the number
  /// of pairs whose history was carried over.
  std::size_t merge_from(const std::vector<std::uint32_t>& ni, const std::vector<std::uint32_t>& nj,
                         const std::vector<std::int8_t>& nsx, const std::vector<std::int8_t>& nsy,
                         const std::vector<std::int8_t>& nsz);

  /// Follows a renumbering of the grains (new index of old grain g is
  /// new_index[g]): pairs are renamed, put back in (i < j) order — exchanging
  /// i and j negates the image shift and the history columns flagged in `odd`
  /// — and sorted again by (i, j).
  void renumber(const std::vector<std::uint32_t>& new_index, const std::vector<bool>& odd);

  /// Removes all pairs (columns stay declared).
  void clear();
  /// Resizes every per-pair column to n (used by checkpoint loading).
  void resize(std::size_t n);

  // -- identity and geometry --
  std::vector<std::uint32_t> i, j;
  std::vector<std::int8_t> shx, shy, shz;  ///< image of j: s_j + shift

  // -- history: history[c][p] --
  std::vector<std::vector<double>> history;
  std::vector<std::string> names;

  // -- results of the force evaluation (see the top of this file) --
  std::vector<std::uint8_t> state;       ///< ContactFlag bits (kInRange, kTouching, kDistant, ...)
  std::vector<double> fx, fy, fz;        ///< force exerted by i on j (N)
  std::vector<double> fn;                ///< total normal force (N, repulsive > 0)
  std::vector<double> tix, tiy, tiz;     ///< torque on i (N m)
  std::vector<double> tjx, tjy, tjz;     ///< torque on j (N m)
};

}  // namespace wetdem
