// ParamValues lookups and module-kind names.
#include "wetdem/params.hpp"

#include <stdexcept>

#include "wetdem/module.hpp"

namespace wetdem {

const ParamValue& ParamValues::find(std::string_view name) const {
  for (const auto& v : values_)
    if (v.name == name) return v;
  throw std::logic_error("parameter '" + std::string(name) + "' is not declared by this module");
}

bool ParamValues::has(std::string_view name) const {
  for (const auto& v : values_)
    if (v.name == name) return true;
  return false;
}

double ParamValues::real(std::string_view name) const { return find(name).number; }
long long ParamValues::integer(std::string_view name) const {
  return static_cast<long long>(find(name).number);
}
bool ParamValues::flag(std::string_view name) const { return find(name).number != 0.0; }
const std::string& ParamValues::text(std::string_view name) const { return find(name).text; }

const char* to_string(ModuleKind kind) {
  switch (kind) {
    case ModuleKind::ContactLaw: return "contact_law";
    case ModuleKind::Protocol: return "protocol";
    case ModuleKind::Integrator: return "integrator";
  }
  return "unknown";
}

}  // namespace wetdem
