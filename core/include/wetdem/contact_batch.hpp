// wetdem/contact_batch.hpp — the data a contact law sees: one batch of pairs.
//
// The kernel walks the contact store in fixed-size chunks.  For each chunk it
// keeps the pairs that are within reach of some law (surface gap D below the
// largest declared range), computes their geometry and kinematics into the
// structure-of-arrays below, copies each law's history columns of those pairs
// into batch-local arrays, zeroes the accumulators, and then calls every law
// of the composition once, in recipe order, on the whole batch; afterwards it
// copies the history back into the store.  A law loops over k = 0 .. n-1; it
// never sees particles or the store directly.
//
// Every array below is contiguous in k, holds at least n (<= kMaxBatch)
// entries, starts on a kBatchAlign-byte boundary and does not overlap any
// other array of the batch.  So a law's loop can be a branch-free
// `#pragma omp simd` loop over plain k-indexed arrays (see contactlaws/*):
// copy the pointers it uses into local `__restrict` variables first (the
// compiler must otherwise assume that a store may change them), write conditions as
// selects (c ? a : b) rather than `continue`, and combine bool conditions
// with & and | rather than && and || (GCC 12 does not vectorise some of the
// latter).  wetdem_add_module() compiles
// modules with -fopenmp-simd -fno-math-errno -fno-trapping-math, without
// which GCC does not vectorise a loop with a sqrt or a guarded division
// (none of these flags changes a result).
//
// Conventions (docs/MODEL.md §2):
//   * n is the unit normal from i to j (minimum image);  r the centre distance;
//   * h = R_i + R_j - r is the normal deflection (contact when h > 0), D = -h;
//   * forces are those exerted BY i ON j; a repulsive normal force is positive:
//       F_ij = fn * n + ft          (the kernel applies -F_ij to i);
//   * moments m are those exerted on i (the kernel applies -m to j), on top of
//     the moments of ft about the centres, which the kernel adds itself.
#pragma once
#include <cstddef>
#include <cstdint>

namespace wetdem {

/// Bits of ContactBatch::flags (and of ContactStore::state).
enum ContactFlag : std::uint8_t {
  kInRange = 1u << 0,   ///< kernel: pair was evaluated this step
  kTouching = 1u << 1,  ///< kernel: h > 0
  kDistant = 1u << 2,   ///< law: an interaction acts at D > 0 (e.g. a meniscus) -> counts in zd
  kSliding = 1u << 3,   ///< law: the tangential force is on the Coulomb cone
  kRolling = 1u << 4,   ///< law: the rolling/pivoting moment is at its threshold
};

/// Terms of the stored energy a law reports (ContactBatch::energy, ABI 7).
enum EnergyTerm : unsigned {
  kEnergyNormal = 0,      ///< elastic normal energy (J)
  kEnergyTangential = 1,  ///< elastic tangential energy (J)
  kEnergyRolling = 2,     ///< elastic rolling and pivoting energy (J)
  kEnergyCapillary = 3,   ///< capillary potential energy (J)
  kEnergyTerms = 4,
};

/// Largest number of pairs in one batch.
inline constexpr std::size_t kMaxBatch = 128;
/// Alignment (bytes) of every array of a batch.
inline constexpr std::size_t kBatchAlign = 64;

struct ContactBatch {
  std::size_t n = 0;    ///< number of pairs in the batch (<= kMaxBatch)
  double dt = 0.0;      ///< time step of the current step (s)

  // -- identity ------------------------------------------------------------
  const std::uint32_t* pair = nullptr;  ///< index of the pair in the contact store (informative)
  const std::uint32_t* i = nullptr;     ///< first particle (i < j)
  const std::uint32_t* j = nullptr;     ///< second particle

  // -- geometry (read only) ------------------------------------------------
  const double* nx = nullptr;  ///< unit normal i -> j
  const double* ny = nullptr;
  const double* nz = nullptr;
  const double* r = nullptr;      ///< centre distance (m)
  const double* h = nullptr;      ///< normal deflection R_i + R_j - r (m); gap D = -h
  const double* Rstar = nullptr;  ///< effective radius R_i R_j / (R_i + R_j) (m)
  const double* mstar = nullptr;  ///< effective mass m_i m_j / (m_i + m_j) (kg)
  const double* inv_mstar = nullptr;  ///< its inverse (m_i + m_j) / (m_i m_j) (1/kg), ABI 4

  // -- kinematics (read only) ----------------------------------------------
  /// Relative velocity of the centres, v_j - v_i, including the affine
  /// (cell-deformation) part (m/s).
  const double* dvx = nullptr;
  const double* dvy = nullptr;
  const double* dvz = nullptr;
  /// dh/dt = −(v_j − v_i)·n (m/s), > 0 while the pair closes (ABI 4).
  const double* hdot = nullptr;
  /// Relative velocity of the contact points (j with respect to i):
  /// dv - (l_i w_i + l_j w_j) x n, with lever arms l = R - h/2 (m/s).
  const double* vcx = nullptr;
  const double* vcy = nullptr;
  const double* vcz = nullptr;
  /// Relative angular velocity w_i - w_j (rad/s), as in docs/MODEL.md §3 (rolling).
  const double* wrx = nullptr;
  const double* wry = nullptr;
  const double* wrz = nullptr;
  /// Mean angular velocity (w_i + w_j)/2 (rad/s): the spin about n of a
  /// rigidly rotating pair, used to turn tangential history objectively.
  const double* wmx = nullptr;
  const double* wmy = nullptr;
  const double* wmz = nullptr;

  // -- per-pair history of THIS law (read/write) ---------------------------
  /// hist[c][k] is history column c (in the order the law declared them) of
  /// pair k of the batch: a batch-local copy, read from the store before the
  /// first law and written back after the last (a value the law leaves
  /// unchanged stays as it was).  Columns start at 0 for a new pair; the
  /// kernel zeroes them when the pair goes out of reach of every law.
  /// (ABI 2 and earlier: hist[c][pair[k]], the store's columns themselves.)
  double* const* hist = nullptr;

  // -- shared per-pair quantities, zeroed by the kernel before the first law --
  double* fn_elastic = nullptr;  ///< elastic normal force F_N^E (N, repulsive > 0) — written by the normal law
  double* kn = nullptr;          ///< tangent normal stiffness dF_N^E/dh (N/m) — written by the normal law
  /// Stiffness (N/m) the time step must resolve for this pair besides kn
  /// (ABI 4).  A normal law sets it for a pair that is closing, touching or
  /// not yet, to the stiffness at the deflection the approach will reach, so
  /// that a collision is resolved from its first step (a Hertz contact has no
  /// stiffness at first touch), and for an opening contact to the peak of its
  /// collision, so that dt does not grow while it unloads.  The kernel takes
  /// dt <= fraction sqrt(m* / max(kn, k_step)) over the pairs of the step
  /// (TimeStepPolicy, system.hpp); it never enters a force.  Zeroed by the
  /// kernel and owned by the normal law (which may overwrite it, and may set
  /// it only for the pairs with the batch's largest k_step/m*: the kernel
  /// uses the maximum); a law after the normal one may only raise it.
  double* k_step = nullptr;
  double* fn = nullptr;          ///< total normal force (N, repulsive > 0) — every law adds its part
  double* ftx = nullptr;         ///< tangential force on j (N), in the tangent plane
  double* fty = nullptr;
  double* ftz = nullptr;
  double* mx = nullptr;          ///< rolling/pivoting moment on i (N m); j receives -m
  double* my = nullptr;
  double* mz = nullptr;
  /// ContactFlag bits; laws may OR in kDistant, kSliding, kRolling.  One
  /// 64-bit word per pair (the store keeps a byte): GCC sizes a vector loop
  /// on the narrowest type in it, so a byte here would make a law's loop
  /// handle 64 pairs per iteration and leave the rest of a batch of ~80 pairs
  /// to scalar code; with a word it keeps the width of a double (8 pairs).
  std::uint64_t* flags = nullptr;

  // -- energy budget (ABI 7): nullptr unless the run asks for it --
  /// energy[t][k]: stored energy of term t (EnergyTerm) of pair k (J) after
  /// this step, zeroed by the kernel before the first law; a law that stores
  /// energy adds its own, in a loop of its own behind one test of this
  /// pointer per batch (so that it costs nothing when off).  The kernel
  /// measures each law's work on the grains itself; what a law's work does
  /// not store, it dissipated (docs/energy.md).
  double* const* energy = nullptr;
};

}  // namespace wetdem
