// wetdem/neighbour.hpp — linked cells + Verlet list with a skin.
//
// The list holds every pair closer than R_i + R_j + range + skin (range = the
// largest range of the loaded laws).  It is rebuilt when a pair outside it
// could have come within R_i + R_j + range.  Between rebuilds a pair's
// separation changes both by the grains' own displacements and by the cell's
// deformation: with d_max the largest displacement of a grain since the
// rebuild and λ = min_α L_α / L_α(rebuild), a pair that was outside the list
// is still out of reach while
//       2 d_max + (1 − λ) (2 R_max + range + skin) < skin,
// which is the rebuild criterion (λ ≥ 1 contributes nothing).
// At a rebuild, positions are wrapped into [0, 1), the grains are binned on a
// grid of cells no smaller than the cut-off, and the candidate pairs of each
// grain are found in the 27 surrounding cells (all pairs by minimum image when
// the cell holds fewer than 3 bins per axis).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "wetdem/cell.hpp"
#include "wetdem/contact_store.hpp"
#include "wetdem/particles.hpp"

namespace wetdem {

/// Throws SimulationError naming the first grain whose reduced position is
/// not finite (a diverged integration), before anything bins positions.
void check_finite_positions(const Particles& p);

class NeighbourList {
 public:
  double skin = 0.0;   ///< (m)
  double range = 0.0;  ///< largest law range (m)

  /// True when the list may be missing a pair within reach (criterion above).
  bool needs_rebuild(const Particles& p, const Cell& c) const;
  /// The largest squared displacement since the rebuild (m²), the largest
  /// radius, and whether a displacement is NaN, over some of the grains: the
  /// pieces of needs_rebuild()'s scan, for a caller that makes them in its
  /// own pass over the grains (merged with max and or: any order).
  struct Scan {
    double d2max = 0.0, rmax = 0.0;
    bool nan = false;
    void merge(const Scan& o) {
      d2max = o.d2max > d2max ? o.d2max : d2max;
      rmax = o.rmax > rmax ? o.rmax : rmax;
      nan = nan || o.nan;
    }
  };
  /// Whether the list can be checked from a Scan (it exists, for these grains).
  bool scannable(const Particles& p) const { return valid && ref_sx.size() == p.size(); }
  /// The scan of grains [g0, g1) in cell c (scannable() must hold).
  Scan scan(const Particles& p, const Cell& c, std::size_t g0, std::size_t g1) const;
  /// needs_rebuild() from the scan of every grain (scannable() must hold).
  bool needs_rebuild(const Scan& all, const Cell& c) const;
  /// Wraps positions, finds the candidate pairs and merges them into `store`.
  void rebuild(Particles& p, const Cell& c, ContactStore& store);

  long rebuilds() const { return rebuilds_; }
  /// Reference state of the last rebuild (saved in checkpoints so that a
  /// resumed run rebuilds at exactly the same steps).
  std::vector<double> ref_sx, ref_sy, ref_sz;
  double ref_L[3] = {0, 0, 0};
  long rebuilds_ = 0;
  bool valid = false;  ///< false until the first rebuild (and after set-up changes)

 private:
  void candidates_binned(const Particles& p, const Cell& c, double rmax);
  void candidates_all_pairs(const Particles& p, const Cell& c);
  // scratch, reused between rebuilds
  std::vector<std::uint32_t> ni_, nj_;
  std::vector<std::int8_t> nsx_, nsy_, nsz_;
  std::vector<std::uint32_t> bin_start_, bin_of_, order_;
  struct Candidate {
    std::uint32_t j;
    std::int8_t sx, sy, sz;
  };
  std::vector<Candidate> row_;
};

}  // namespace wetdem
