// An integrator whose constructor refuses a combination its ParamSpec table
// cannot express (as user modules do): the recipe must name the key.
#include "wetdem/integrator.hpp"
#include "wetdem/module.hpp"
#include "wetdem/params.hpp"

namespace {
const wetdem::ParamSpec kParams[] = {
    wetdem::int_param("order", 3, 1, 9, "predictor order: 3 or 5"),
};

class Picky final : public wetdem::Integrator {
 public:
  explicit Picky(const wetdem::ParamValues& p) {
    if (p.integer("order") != 3 && p.integer("order") != 5) throw wetdem::ParamError("order", "must be 3 or 5");
  }
  void step(wetdem::System&) override {}
};
}  // namespace

WETDEM_INTEGRATOR("picky", "1.0", "refuses an even order in its constructor", kParams, Picky)
