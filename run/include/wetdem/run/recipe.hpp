// wetdem/run/recipe.hpp — a run is one JSON recipe.
//
// load_recipe() reads the file, applies the command-line overrides
// (--set /json/pointer=value), validates every section (unknown keys, wrong
// types and out-of-range values are refused with the JSON pointer), loads the
// modules it names, creates the laws and protocols (which validates their
// parameters and the composition) and fills in every default: `resolved` is
// the complete recipe, written to DIR/run.json.  A stage may change some laws'
// parameters for its own duration (/protocol/k/contact_laws, e.g. a rolling
// damping during the aggregation only).  The format, by example, is in
// README.md; recipes/ has the paper's runs.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "wetdem/run/json_check.hpp"
#include "wetdem/module_loader.hpp"
#include "wetdem/protocol.hpp"
#include "wetdem/system.hpp"

namespace wetdem::io {

struct DiameterSpec {
  std::string distribution = "mono";  ///< mono | uniform | lognormal
  double value = 0;                   ///< mono (m)
  double min = 0, max = 0;            ///< uniform bounds; lognormal clip (m)
  double median = 0, sigma = 0;       ///< lognormal: median (m) and σ of ln d
};

class CheckpointReader;

/// /particles/from: the final state of another run's folder, which this run
/// continues (grains, cell, contacts with their history, integrator state).
struct SourceRun {
  std::filesystem::path folder;                         ///< absolute
  nlohmann::json recipe;                                ///< its run.json
  std::shared_ptr<const CheckpointReader> checkpoint;  ///< its checkpoint.bin, read and verified
  nlohmann::json meta;                                  ///< the checkpoint's meta section
  std::size_t stage_offset = 0;  ///< stages run before this run's first (their seeds continue the source's)
};

struct ParticleSpec {
  long long count = 0;
  DiameterSpec diameter;
  double density = 2500;        ///< kg/m³
  std::filesystem::path file;   ///< explicit configuration (CSV), empty if none
  std::shared_ptr<const SourceRun> from;  ///< /particles/from, null if none
};

struct CellSpec {
  std::array<double, 3> L{NAN, NAN, NAN};  ///< edges (m); NaN when a preparation sets them
  double mass_factor = 1.0;                ///< M_c = mass_factor × total grain mass
  double viscosity = 0.0;                  ///< η_c (kg/s): cell damping force −η_c dL/dt
  double max_strain_rate = 0.0;            ///< 1/s, 0 = unbounded
};

/// A module named in the recipe, with its validated parameters.
struct ModuleUse {
  std::string name;
  std::string pointer;  ///< e.g. "/contact_laws/1"
  ModuleInfo info;
  ParamValues params;
};

struct OutputSpec {
  double checkpoint_minutes = 5;
  double progress_seconds = 2;
  bool vtk = true, xyz = true, plots = true;
  bool lammps = false;  ///< LAMMPS dump custom + dump local state files
  bool energy_budget = false;  ///< the energy budget (docs/energy.md) in the protocols' tables
};

struct Recipe {
  nlohmann::json resolved;          ///< complete recipe, defaults filled in
  std::filesystem::path file;       ///< where it was read from (may be empty)
  std::filesystem::path base_dir;   ///< folder relative paths refer to
  std::string title;
  std::uint64_t seed = 1;

  ParticleSpec particles;
  CellSpec cell;
  std::vector<ModuleUse> laws;
  std::vector<std::shared_ptr<const ContactLaw>> law_objects;
  ModuleUse integrator;
  std::vector<ModuleUse> protocols;
  std::vector<std::shared_ptr<Protocol>> protocol_objects;
  /// Per stage, the laws in force: law_objects, but for the laws whose
  /// parameters the stage's /protocol/k/contact_laws changes.
  std::vector<std::vector<std::shared_ptr<const ContactLaw>>> stage_law_objects;

  TimeStepPolicy time_step;
  double skin_over_a = 0.2;      ///< neighbour skin in units of the reference diameter
  int sort_interval = 20;        ///< neighbour rebuilds between spatial renumberings (0 = never)
  double max_overlap = 0.25;     ///< blow-up threshold (fraction of the smaller radius)
  double scale_a = NAN;          ///< /scales/a (m), NaN = mean diameter
  double scale_F0 = NAN;         ///< /scales/F0 (N), NaN = from the capillary law
  OutputSpec output;
  std::vector<std::filesystem::path> module_paths;
  std::shared_ptr<ModuleLoader> loader;
};

/// Applies one override "/json/pointer=value"; value is parsed as JSON, or
/// taken as a string when it is not valid JSON.  Throws RecipeError.
void apply_override(nlohmann::json& recipe, const std::string& assignment);

/// Reads, overrides, validates and resolves a recipe.  Throws RecipeError
/// (bad input), ModuleError (module not found or refused).
Recipe load_recipe(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
/// Same from a JSON value; relative paths are taken from `base_dir`.
Recipe parse_recipe(nlohmann::json j, const std::filesystem::path& base_dir,
                    const std::vector<std::string>& overrides = {});

/// The JSON Schema (draft 2020-12) of a recipe, generated from the kernel's
/// tables and the parameter tables of every module `loader` finds
/// (`wetdem check --schema`).
nlohmann::json recipe_schema(ModuleLoader& loader);

}  // namespace wetdem::io
