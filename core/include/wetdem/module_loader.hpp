// wetdem/module_loader.hpp — finding and loading modules at run time.
//
// A module `NAME` of kind K lives in a file named
//     wetdem_law_NAME.so | wetdem_protocol_NAME.so | wetdem_integrator_NAME.so
// searched, in order, in: the recipe's own /modules/paths, the folders of
// $WETDEM_MODULE_PATH (':'-separated), and the modules of this library: the
// build tree's module folder when the kernel library is the build tree's, or
// <libdir>/wetdem/modules next to the installed library (wherever the install
// prefix is).  The first file found is loaded
// (dlopen), its entry point `wetdem_module_descriptor` is called and the
// descriptor checked: ABI version (a mismatch is refused with both versions),
// kind and name.  Libraries stay loaded for the life of the process.
#pragma once
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetdem/module.hpp"

namespace wetdem {

class ModuleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ModuleInfo {
  std::filesystem::path file;  ///< "<built-in>" for built-in modules
  const ModuleDescriptor* descriptor = nullptr;
};

class ModuleLoader {
 public:
  explicit ModuleLoader(std::vector<std::filesystem::path> search_path);
  /// The standard search path with the recipe's own folders first.
  static std::vector<std::filesystem::path> default_search_path(
      const std::vector<std::filesystem::path>& recipe_paths = {});
  const std::vector<std::filesystem::path>& search_path() const { return search_; }

  /// File name of module `name` of `kind`, e.g. "wetdem_law_hertz.so".
  static std::string file_name(ModuleKind kind, const std::string& name);
  /// Finds and loads a module by kind and name; throws ModuleError.
  const ModuleInfo& find(ModuleKind kind, const std::string& name);
  /// Loads a module from an explicit file; throws ModuleError.
  const ModuleInfo& open(const std::filesystem::path& file);

  /// Every module found on the search path (and the built-ins); files that
  /// fail to load are listed with their error.
  struct Listing {
    std::filesystem::path file;
    const ModuleDescriptor* descriptor = nullptr;
    std::string error;
  };
  std::vector<Listing> discover();

 private:
  std::vector<std::filesystem::path> search_;
  std::map<std::string, ModuleInfo> loaded_;  // by canonical file path
};

/// Descriptors of the modules compiled into the kernel (velocity_verlet).
std::vector<const ModuleDescriptor*> builtin_modules();

}  // namespace wetdem
