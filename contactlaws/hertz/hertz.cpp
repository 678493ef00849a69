// `hertz` — Hertz elastic normal force (docs/MODEL.md §3, paper eq. 1):
//   F_N^E = (4/3) E* sqrt(R*) h^(3/2),   E* = E / (2 (1 − ν²))     (h > 0)
//   K_N   = dF_N^E/dh = 2 E* sqrt(R* h)
// For equal spheres of diameter a (R* = a/4) this is E/(3(1 − ν²)) sqrt(a) h^(3/2).
// Roles: normal.  Writes fn_elastic and kn (read by mindlin, viscous,
// rolling_pivoting) and adds F_N^E to fn.  No history.
// Time step: for a closing pair (touching or within reach of another law,
// e.g. a meniscus), the stiffness at the deflection the approach will reach,
// K_N(h_peak), goes to k_step (contact_batch.hpp), so that dt resolves the
// collision from its first step: at first touch K_N = 0.  An opening contact
// gets the peak of its collision by the same energy balance, so that dt does
// not grow while it unloads (velocity Verlet is symplectic at a constant
// step only: tests/test_time_step.cpp).  Only the pair with
// the largest k_step/m* of the batch gets it (the kernel uses the maximum;
// this keeps the root out of the vector loop: one per batch).
#include <cmath>

#include "wetdem/contact_law.hpp"
#include "wetdem/laws/hertz_force.hpp"
#include "wetdem/module.hpp"

namespace {

using namespace wetdem;

const ParamSpec kParams[] = {
    real_param("E", "Pa", 7.0e10, 0.0, kUnbounded, "Young's modulus of the grains (glass: 70 GPa)", true),
    real_param("nu", "1", 0.3, -1.0, 0.5, "Poisson's ratio of the grains", true),
};

class Hertz final : public ContactLaw {
 public:
  explicit Hertz(const ParamValues& p) : E_(p.real("E")), nu_(p.real("nu")), estar_(laws::hertz_estar(E_, nu_)) {}

  unsigned roles() const override { return kRoleNormal; }
  unsigned provides() const override { return kQuantityFnElastic | kQuantityKn; }
  unsigned scales() const override { return kScaleYoungModulus | kScalePoissonRatio; }
  double scale(LawScale which) const override {
    return which == kScaleYoungModulus ? E_ : which == kScalePoissonRatio ? nu_ : NAN;
  }

  // Branch-free simd loop (contact_batch.hpp).
  void compute(const ContactBatch& b) const override {
    const std::size_t n = b.n;
    const double estar = estar_;
    const double* __restrict h = b.h;
    const double* __restrict Rstar = b.Rstar;
    double* __restrict fe = b.fn_elastic;
    double* __restrict kn = b.kn;
    double* __restrict fn = b.fn;
    const double* __restrict mstar = b.mstar;
    const double* __restrict inv_mstar = b.inv_mstar;
    const double* __restrict hdot = b.hdot;
    double* __restrict ks = b.k_step;  // scratch first: q = (k_peak/m*)^5 / (32 E*^5)
    const double half_inv_estar = 0.5 / estar;
    double qmax = 0.0;
#pragma omp simd reduction(max : qmax)
    for (std::size_t k = 0; k < n; ++k) {
      const bool touch = h[k] > 0.0;  // open: the kernel has zeroed fn_elastic and kn
      const laws::HertzForce f = laws::hertz_force(estar, Rstar[k], touch ? h[k] : 0.0);
      fe[k] = touch ? f.fn : fe[k];
      kn[k] = touch ? f.kn : kn[k];
      fn[k] = touch ? fn[k] + f.fn : fn[k];
      const double vn = hdot[k];  // closing speed
      const double im = inv_mstar[k], im2 = im * im;
      const double s = f.kn * half_inv_estar;  // sqrt(R* h+), 0 when apart
      const double q = vn > 0.0 || touch ? laws::hertz_peak_s5(estar, Rstar[k], mstar[k], s, vn) * (im2 * im2 * im) : 0.0;
      ks[k] = q;
      qmax = q > qmax ? q : qmax;
    }
    // The pairs with the largest q (usually one) get k_step = K_N(h_peak):
    // K_N(h_peak)/m* = 2 E* q^(1/5) is the same for all of them.
    const double kpm = qmax > 0.0 ? 2.0 * estar * std::pow(qmax, 0.2) : 0.0;
#pragma omp simd
    for (std::size_t k = 0; k < n; ++k) ks[k] = ks[k] == qmax ? kpm * mstar[k] : 0.0;
    if (b.energy != nullptr) {  // energy budget: (8/15) E* sqrt(R*) h^(5/2) = (2/5) F_N^E h
      double* __restrict un = b.energy[kEnergyNormal];
#pragma omp simd
      for (std::size_t k = 0; k < n; ++k) un[k] += h[k] > 0.0 ? 0.4 * fe[k] * h[k] : 0.0;
    }
  }

 private:
  double E_, nu_, estar_;
};

}  // namespace

WETDEM_CONTACT_LAW("hertz", "1.0", "Hertz normal elasticity F = (4/3) E* sqrt(R*) h^1.5, E* = E/(2(1-nu^2))", kParams,
                   Hertz)
