// Reduced quantities of MODEL.md §1.
#include <cmath>

#include "wetdem/protocol.hpp"

namespace wetdem {

double Scales::V_star() const { return std::sqrt(F0 * D_r / m_a); }

double Scales::kappa(double P) const {
  if (std::isfinite(E) && std::isfinite(nu) && E > 0) return std::pow(E / ((1.0 - nu * nu) * P), 2.0 / 3.0);
  if (std::isfinite(K_N) && K_N > 0) return K_N / (a * P);
  return NAN;
}

}  // namespace wetdem
