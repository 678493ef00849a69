// Run-time module loading (see wetdem/module_loader.hpp).
#include "wetdem/module_loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

namespace wetdem {

const ModuleDescriptor* builtin_velocity_verlet();

std::vector<const ModuleDescriptor*> builtin_modules() { return {builtin_velocity_verlet()}; }

namespace fs = std::filesystem;

ModuleLoader::ModuleLoader(std::vector<fs::path> search_path) : search_(std::move(search_path)) {}

std::vector<fs::path> ModuleLoader::default_search_path(const std::vector<fs::path>& recipe_paths) {
  std::vector<fs::path> out(recipe_paths.begin(), recipe_paths.end());
  if (const char* env = std::getenv("WETDEM_MODULE_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) out.emplace_back(item);
  }
  // Where this library lies: the build tree's module folder when it is the
  // build tree's library, else <libdir>/wetdem/modules of its installation.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&builtin_modules), &info) && info.dli_fname) {
    std::error_code ec;
    const fs::path lib_dir = fs::weakly_canonical(fs::path(info.dli_fname), ec).parent_path();
#ifdef WETDEM_BUILD_CORE_DIR
    if (!ec && lib_dir == fs::weakly_canonical(WETDEM_BUILD_CORE_DIR, ec)) {
      out.emplace_back(WETDEM_BUILD_MODULE_DIR);
      return out;
    }
#endif
    out.push_back(lib_dir / "wetdem" / "modules");
  }
  return out;
}

std::string ModuleLoader::file_name(ModuleKind kind, const std::string& name) {
  const char* k = kind == ModuleKind::ContactLaw ? "law" : kind == ModuleKind::Protocol ? "protocol" : "integrator";
  return std::string("wetdem_") + k + "_" + name + ".so";
}

const ModuleInfo& ModuleLoader::open(const fs::path& file) {
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(file, ec);
  const std::string key = (ec ? file : canon).string();
  if (auto it = loaded_.find(key); it != loaded_.end()) return it->second;
  if (!fs::exists(file)) throw ModuleError("module file " + file.string() + " does not exist");
  void* handle = dlopen(key.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw ModuleError("cannot load module " + key + ": " + (why ? why : "unknown dlopen error"));
  }
  dlerror();
  void* sym = dlsym(handle, kModuleEntryPoint);
  if (!sym) {
    dlclose(handle);
    throw ModuleError("module " + key + " does not export the entry point '" + kModuleEntryPoint +
                      "' (was it written with WETDEM_CONTACT_LAW / WETDEM_PROTOCOL / WETDEM_INTEGRATOR?)");
  }
  using Entry = const ModuleDescriptor* (*)();
  const ModuleDescriptor* d = reinterpret_cast<Entry>(sym)();
  if (!d) {
    dlclose(handle);
    throw ModuleError("module " + key + ": its entry point returned no descriptor");
  }
  if (d->abi_version != kAbiVersion) {
    std::ostringstream m;
    m << "module " << key << " was built for wetdem module ABI " << d->abi_version << ", but this wetdem has ABI "
      << kAbiVersion << ": rebuild the module against this version's headers";
    dlclose(handle);
    throw ModuleError(m.str());
  }
  const bool has_factory = (d->kind == ModuleKind::ContactLaw && d->create_contact_law) ||
                           (d->kind == ModuleKind::Protocol && d->create_protocol) ||
                           (d->kind == ModuleKind::Integrator && d->create_integrator);
  if (!d->name || !has_factory) {
    dlclose(handle);
    throw ModuleError("module " + key + ": malformed descriptor (no name or no factory for its kind)");
  }
  // The handle is never closed: objects created by the module live as long as the process.
  return loaded_.emplace(key, ModuleInfo{fs::path(key), d}).first->second;
}

const ModuleInfo& ModuleLoader::find(ModuleKind kind, const std::string& name) {
  static std::map<std::string, ModuleInfo> builtins;
  for (const ModuleDescriptor* d : builtin_modules())
    if (d->kind == kind && name == d->name)
      return builtins.emplace(name, ModuleInfo{"<built-in>", d}).first->second;
  const std::string fname = file_name(kind, name);
  for (const auto& dir : search_) {
    const fs::path f = dir / fname;
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) continue;
    const ModuleInfo& info = open(f);
    if (info.descriptor->kind != kind || name != info.descriptor->name)
      throw ModuleError("module file " + info.file.string() + " declares " + to_string(info.descriptor->kind) +
                        " '" + info.descriptor->name + "', expected " + to_string(kind) + " '" + name + "'");
    return info;
  }
  std::ostringstream m;
  m << "no " << to_string(kind) << " module named '" << name << "' (file " << fname << ") in the search path:";
  for (const auto& dir : search_) m << "\n  " << dir.string();
  m << "\n(run `wetdem modules` to list what is available; add folders with WETDEM_MODULE_PATH or /modules/paths)";
  throw ModuleError(m.str());
}

std::vector<ModuleLoader::Listing> ModuleLoader::discover() {
  std::vector<Listing> out;
  for (const ModuleDescriptor* d : builtin_modules()) out.push_back({"<built-in>", d, ""});
  std::vector<std::string> seen;
  for (const auto& dir : search_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("wetdem_", 0) == 0 && e.path().extension() == ".so") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const std::string n = f.filename().string();
      const bool shadowed = std::find(seen.begin(), seen.end(), n) != seen.end();
      try {
        const ModuleInfo& info = open(f);
        out.push_back({info.file, info.descriptor, shadowed ? "shadowed by an earlier folder of the search path" : ""});
      } catch (const ModuleError& e) {
        out.push_back({f, nullptr, e.what()});
      }
      seen.push_back(n);
    }
  }
  return out;
}

}  // namespace wetdem
