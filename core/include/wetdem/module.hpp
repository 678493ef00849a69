// wetdem/module.hpp — what a module exports.
//
// A module is a shared library with one extern "C" entry point,
//     const wetdem::ModuleDescriptor* wetdem_module_descriptor();
// returning a static descriptor: the ABI version it was built for (checked by
// the loader), its kind, name, version, parameters and a factory.  The
// WETDEM_CONTACT_LAW / WETDEM_PROTOCOL / WETDEM_INTEGRATOR macros below write
// the entry point for you:
//
//     static const wetdem::ParamSpec kParams[] = {
//       wetdem::real_param("K_N", "N/m", NAN, 0, wetdem::kUnbounded, "normal stiffness", true), ...};
//     WETDEM_CONTACT_LAW("linear", "1.0", "linear spring-dashpot ...", kParams, LinearLaw)
//
// where LinearLaw has a constructor LinearLaw(const wetdem::ParamValues&) that
// throws wetdem::ParamError for invalid combinations.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>

#include "wetdem/abi.hpp"
#include "wetdem/params.hpp"

namespace wetdem {

class ContactLaw;
class Protocol;
class Integrator;

enum class ModuleKind : std::uint32_t { ContactLaw = 1, Protocol = 2, Integrator = 3 };
const char* to_string(ModuleKind kind);  ///< "contact_law", "protocol", "integrator"

struct ModuleDescriptor {
  std::uint32_t abi_version;  ///< WETDEM_ABI_VERSION the module was compiled against
  ModuleKind kind;
  const char* name;           ///< name used in recipes, e.g. "hertz"
  const char* version;        ///< the module's own version
  const char* summary;        ///< one line
  const ParamSpec* params;    ///< parameter table
  std::size_t n_params;
  /// Factories: exactly the one matching `kind` is non-null.  They throw
  /// ParamError on invalid parameters.
  ContactLaw* (*create_contact_law)(const ParamValues&);
  Protocol* (*create_protocol)(const ParamValues&);
  Integrator* (*create_integrator)(const ParamValues&);
};

namespace detail {
template <std::size_t N>
constexpr const ParamSpec* table_ptr(const ParamSpec (&t)[N]) { return t; }
constexpr const ParamSpec* table_ptr(std::nullptr_t) { return nullptr; }
template <std::size_t N>
constexpr std::size_t table_size(const ParamSpec (&)[N]) { return N; }
constexpr std::size_t table_size(std::nullptr_t) { return 0; }
}  // namespace detail

}  // namespace wetdem

/// PARAMS is a static array of ParamSpec, or nullptr for a module without parameters.
#define WETDEM_DETAIL_ENTRY(KIND, NAME, VERSION, SUMMARY, PARAMS, LAWF, PROTF, INTF)                  \
  extern "C" WETDEM_EXPORT const ::wetdem::ModuleDescriptor* wetdem_module_descriptor() {            \
    static const ::wetdem::ModuleDescriptor d{WETDEM_ABI_VERSION, KIND, NAME, VERSION, SUMMARY,        \
                                              ::wetdem::detail::table_ptr(PARAMS),     \
                                              ::wetdem::detail::table_size(PARAMS), LAWF, PROTF, INTF};                                                 \
    return &d;                                                                                         \
  }

/// Entry point of a contact-law module; TYPE derives from wetdem::ContactLaw.
#define WETDEM_CONTACT_LAW(NAME, VERSION, SUMMARY, PARAMS, TYPE)                                       \
  WETDEM_DETAIL_ENTRY(::wetdem::ModuleKind::ContactLaw, NAME, VERSION, SUMMARY, PARAMS,               \
                      [](const ::wetdem::ParamValues& p) -> ::wetdem::ContactLaw* { return new TYPE(p); }, \
                      nullptr, nullptr)

/// Entry point of a protocol module; TYPE derives from wetdem::Protocol.
#define WETDEM_PROTOCOL(NAME, VERSION, SUMMARY, PARAMS, TYPE)                                          \
  WETDEM_DETAIL_ENTRY(::wetdem::ModuleKind::Protocol, NAME, VERSION, SUMMARY, PARAMS, nullptr,        \
                      [](const ::wetdem::ParamValues& p) -> ::wetdem::Protocol* { return new TYPE(p); }, \
                      nullptr)

/// Entry point of an integrator module; TYPE derives from wetdem::Integrator.
#define WETDEM_INTEGRATOR(NAME, VERSION, SUMMARY, PARAMS, TYPE)                                        \
  WETDEM_DETAIL_ENTRY(::wetdem::ModuleKind::Integrator, NAME, VERSION, SUMMARY, PARAMS, nullptr,      \
                      nullptr,                                                                         \
                      [](const ::wetdem::ParamValues& p) -> ::wetdem::Integrator* { return new TYPE(p); })
