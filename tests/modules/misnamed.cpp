// A valid module whose file name does not match the name it declares.
#include "wetdem/contact_law.hpp"
#include "wetdem/module.hpp"

namespace {
class Nothing final : public wetdem::ContactLaw {
 public:
  explicit Nothing(const wetdem::ParamValues&) {}
  unsigned roles() const override { return wetdem::kRoleCohesion; }
  void compute(const wetdem::ContactBatch&) const override {}
};
}  // namespace

WETDEM_CONTACT_LAW("something_else", "1.0", "declares another name than its file", nullptr, Nothing)
