// wetdem/abi.hpp — the version of the module contract.
//
// Every module (contact law, protocol, integrator) is compiled against the
// kernel headers in core/include/wetdem.  Those headers are the contract: the
// layout of ContactBatch, the virtual interfaces of ContactLaw / Protocol /
// Integrator / StepHooks, the ModuleDescriptor, and System's public members
// (their layout and signatures).  Any change to them that breaks binary
// compatibility bumps WETDEM_ABI_VERSION; the loader refuses a module built for
// another version, naming the file and both versions.  System's private state
// is behind a pointer (System::Impl, core/src/system_impl.hpp): changing it,
// or System's private member functions, needs no bump.
#pragma once
#include <cstdint>

#define WETDEM_ABI_VERSION 7u  // 2: HistoryColumn::odd; 3: Protocol::validate(), batch-local history hist[c][k], aligned batch arrays, 64-bit flags; 4: ContactBatch::k_step, inv_mstar, hdot; 5: System::store_pair_forces (the layout of System); 6: System::Impl, StepHooks instead of the fused Verlet calls, protocol hooks (the driver owns the loop), StateRecord states, ContactLaw::scales() and scale(LawScale), ParamSpec::optional; 7: ContactBatch::energy (the energy budget)

#if defined(_WIN32)
#define WETDEM_EXPORT __declspec(dllexport)
#else
#define WETDEM_EXPORT __attribute__((visibility("default")))
#endif

namespace wetdem {
inline constexpr std::uint32_t kAbiVersion = WETDEM_ABI_VERSION;
/// Name of the single extern "C" entry point every module exports.
inline constexpr const char* kModuleEntryPoint = "wetdem_module_descriptor";
}  // namespace wetdem
