// A module that claims another ABI version: the loader must refuse it, naming
// the file and both versions.
#include "wetdem/contact_law.hpp"
#include "wetdem/module.hpp"

namespace {
class Nothing final : public wetdem::ContactLaw {
 public:
  explicit Nothing(const wetdem::ParamValues&) {}
  unsigned roles() const override { return wetdem::kRoleCohesion; }
  void compute(const wetdem::ContactBatch&) const override {}
};
wetdem::ContactLaw* make(const wetdem::ParamValues& p) { return new Nothing(p); }
}  // namespace

extern "C" __attribute__((visibility("default"))) const wetdem::ModuleDescriptor* wetdem_module_descriptor() {
  static const wetdem::ModuleDescriptor d{999, wetdem::ModuleKind::ContactLaw, "bad_abi", "1.0", "wrong ABI",
                                          nullptr, 0, make, nullptr, nullptr};
  return &d;
}
