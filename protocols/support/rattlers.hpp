// Rattlers and the backbone of the contact network (Agnolin & Roux 2007).
//
// A rattler is a grain that cannot carry a load: one with fewer than
// `min_contacts` force-carrying contacts (h > 0) with grains that are not
// rattlers themselves.  Removal is recursive: taking a rattler away takes its
// contacts away from its neighbours, which may then be rattlers too.  With
// friction a grain needs 2 contacts (two opposite forces), without it 4 (3D).
// Distant menisci do not count: z* is a contact coordination number.
#pragma once
#include <cstddef>
#include <vector>

#include "wetdem/system.hpp"

namespace wetdem::protocols {

struct Backbone {
  std::vector<char> rattler;  ///< per grain: 1 = rattler
  std::size_t rattlers = 0;   ///< number of rattlers
  std::size_t contacts = 0;   ///< contacts between non-rattlers
  /// z* = 2 contacts / non-rattlers (0 when every grain is a rattler).
  double z_star() const;
  /// Fraction of the grains that are rattlers.
  double rattler_fraction() const;
};

/// 2 when the composition has a tangential (friction) law, 4 otherwise.
int default_min_contacts(const System& s);

/// The backbone of the contacts of the last force evaluation (flags
/// kInRange and kTouching of the store).
Backbone find_backbone(const System& s, int min_contacts);

}  // namespace wetdem::protocols
