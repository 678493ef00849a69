// wetdem/contact_law.hpp — the interface every contact-law module implements.
//
// A composition (the recipe's ordered list /contact_laws) is a pipeline: for
// each batch of pairs the kernel calls compute() of every law in order.  Laws
// cooperate through the shared columns of ContactBatch: the normal law writes
// fn_elastic and kn, the tangential law reads them for Coulomb and K_T, the
// damping law reads kn, the capillary law adds its attraction to fn, and so on
// (cf. the normal/damping/tangential/rolling/twisting slots of LAMMPS'
// granular pair style, but with one virtual call per batch, not per contact).
//
// What a law declares lets the kernel check a composition before anything runs:
//   roles()     — which slots it fills; a slot may be filled once (two normal
//                 laws are refused);
//   provides()  — shared quantities it writes (fn_elastic, kn);
//   needs()     — shared quantities it reads; they must be provided by a law
//                 earlier in the list;
//   range()     — the largest surface gap D at which it may act: the neighbour
//                 search covers contact plus the largest range of all laws;
//   history()   — named per-pair columns it keeps (zeroed for a new pair,
//                 carried across neighbour rebuilds, saved in checkpoints);
//   scales()    — material scales it reports (scale()), from which the
//                 protocols form their reduced units (protocols/support/scales.hpp).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "wetdem/contact_batch.hpp"

namespace wetdem {

/// Slots of a pair model (bit mask).
enum LawRole : unsigned {
  kRoleNormal = 1u << 0,      ///< elastic normal force (exclusive)
  kRoleTangential = 1u << 1,  ///< tangential force with friction (exclusive)
  kRoleRolling = 1u << 2,     ///< rolling and pivoting moments (exclusive)
  kRoleDamping = 1u << 3,     ///< dissipative forces
  kRoleCohesion = 1u << 4,    ///< attractive forces (e.g. capillary bridges)
};
inline constexpr unsigned kExclusiveRoles = kRoleNormal | kRoleTangential | kRoleRolling;

/// Shared per-pair quantities (bit mask), see ContactBatch.
enum LawQuantity : unsigned {
  kQuantityFnElastic = 1u << 0,  ///< ContactBatch::fn_elastic
  kQuantityKn = 1u << 1,         ///< ContactBatch::kn
};

/// Material scales a law reports (bit mask), see ContactLaw::scales().  When
/// several laws report one (two capillary laws), the first in the list counts.
enum LawScale : unsigned {
  kScaleGammaCosTheta = 1u << 0,    ///< γ cosθ of a capillary law (N/m): F0 = π a γ cosθ
  kScaleRuptureDistance = 1u << 1,  ///< D_r, distance at which a meniscus breaks (m)
  kScaleYoungModulus = 1u << 2,     ///< E of Hertz contacts (Pa)
  kScalePoissonRatio = 1u << 3,     ///< ν of Hertz contacts (1)
  kScaleNormalStiffness = 1u << 4,  ///< K_N of linear contacts (N/m)
};
inline constexpr int kScaleCount = 5;  ///< the bits of LawScale
inline constexpr unsigned kAllScales = (1u << kScaleCount) - 1;

/// One per-pair history column.
struct HistoryColumn {
  std::string name;  ///< e.g. "ft_x"; stored as "<law>.<name>"
  std::string unit;  ///< e.g. "N"
  /// True when the value changes sign if the roles of i and j are exchanged
  /// (e.g. the components of a force on j or of a moment on i); false for
  /// symmetric values (a stiffness, a flag, the component along n of a moment
  /// on i: both the moment and n change sign).  The kernel renumbers grains for
  /// cache locality and then exchanges i and j of some pairs.
  bool odd = false;
};

class ContactLaw {
 public:
  virtual ~ContactLaw() = default;

  virtual unsigned roles() const = 0;
  virtual unsigned provides() const { return 0; }
  virtual unsigned needs() const { return 0; }
  /// Largest surface gap D (m) at which the law may produce a force or keep
  /// state; 0 for laws acting in contact only.
  virtual double range() const { return 0.0; }
  virtual std::vector<HistoryColumn> history() const { return {}; }

  /// Adds this law's contribution for every pair of the batch.
  /// Must not allocate, must not keep pointers into the batch after returning,
  /// and must be safe to call concurrently on different batches (laws keep no
  /// mutable state outside the history columns).
  virtual void compute(const ContactBatch& batch) const = 0;

  /// The scales this law reports (LawScale bits).  Each must have a finite
  /// scale(); the kernel checks both when the composition is set.
  virtual unsigned scales() const { return 0; }
  /// The value of one scale declared by scales(); NaN otherwise.
  virtual double scale(LawScale /*which*/) const { return NAN; }
};

}  // namespace wetdem
