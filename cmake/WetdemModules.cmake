# wetdem_add_module(<kind> <name> SOURCES <files...> [LIBRARIES <libs...>])
#   kind: law | protocol | integrator
# Builds the shared library wetdem_<kind>_<name>.so that `wetdem` loads at run
# time by name.  Used in-tree (contactlaws/, protocols/) and by out-of-tree
# modules after find_package(wetdem) (see examples/custom_law).
#
# Modules are compiled with WETDEM_SIMD_OPTIONS, which the kernel's force loop
# (core/src/force_evaluation.cpp) and its other per-grain loops (neighbour.cpp,
# velocity_verlet.cpp, left to the auto-vectoriser) use too:
#   -fopenmp-simd        honour `#pragma omp simd` (no OpenMP run time needed);
#   -fno-math-errno      sqrt need not set errno, so it can be vectorised;
#   -fno-trapping-math   selects and guarded divisions may be if-converted.
#   -mtune-ctrl=^use_gather...  (GCC >= 12 on x86 only, when accepted) keeps
#                        GCC from emitting hardware gathers, slower than
#                        scalar loads on AMD Zen.
# None of them changes a floating-point result (no reassociation, no
# flush-to-zero, signed zeros and NaNs kept); they let a branch-free law loop
# vectorise (wetdem/contact_batch.hpp).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang|IntelLLVM")
  set(WETDEM_SIMD_OPTIONS -fopenmp-simd -fno-math-errno -fno-trapping-math)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
     AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|i.86")
    include(CheckCXXCompilerFlag)
    check_cxx_compiler_flag("-mtune-ctrl=^use_gather_2parts,^use_gather_4parts,^use_gather" WETDEM_HAS_TUNE_GATHER)
    if(WETDEM_HAS_TUNE_GATHER)
      list(APPEND WETDEM_SIMD_OPTIONS "-mtune-ctrl=^use_gather_2parts,^use_gather_4parts,^use_gather")
    endif()
  endif()
else()
  set(WETDEM_SIMD_OPTIONS "")
endif()

function(wetdem_add_module kind name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  set(target wetdem_${kind}_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_compile_options(${target} PRIVATE ${WETDEM_SIMD_OPTIONS})
  if(TARGET wetdem::core)
    target_link_libraries(${target} PRIVATE wetdem::core ${ARG_LIBRARIES})
  else()
    target_link_libraries(${target} PRIVATE wetdem_core ${ARG_LIBRARIES})
  endif()
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME ${target} SUFFIX ".so"
                                             CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED WETDEM_MODULE_BUILD_DIR)  # in-tree: all modules in one folder, installed with the library
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${WETDEM_MODULE_BUILD_DIR}
                                               INSTALL_RPATH "$ORIGIN/../..")
    install(TARGETS ${target} LIBRARY DESTINATION ${WETDEM_MODULE_INSTALL_DIR})
    set_property(GLOBAL APPEND PROPERTY WETDEM_MODULE_TARGETS ${target})
  endif()
endfunction()
