# The kernel: grains, periodic cell, neighbour search, contact store, force
# evaluation, integrators, module loader.  Its public headers are the module
# contract (include/wetdem/*.hpp).
add_library(wetdem_core SHARED
  src/params.cpp
  src/particles.cpp
  src/contact_store.cpp
  src/neighbour.cpp
  src/system.cpp
  src/force_evaluation.cpp
  src/pair_pipeline.cpp
  src/velocity_verlet.cpp
  src/cell_control.cpp
  src/module_loader.cpp
  src/state_record.cpp
  src/energy.cpp
)
add_library(wetdem::core ALIAS wetdem_core)
# The force loop is written as simd loops; the neighbour list and the
# integrator are plain per-grain loops.  WETDEM_SIMD_OPTIONS
# (cmake/WetdemModules.cmake) lets the compiler vectorise all of them.
set_source_files_properties(src/system.cpp src/force_evaluation.cpp src/pair_pipeline.cpp src/neighbour.cpp src/velocity_verlet.cpp
                            PROPERTIES COMPILE_OPTIONS "${WETDEM_SIMD_OPTIONS}")
target_include_directories(wetdem_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/contactlaws/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(wetdem_core PRIVATE OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
# Module folders: the build tree's (used only by the library in the build tree)
# and, relative to wherever the installed library lies, ../wetdem/modules.
target_compile_definitions(wetdem_core PRIVATE
  WETDEM_BUILD_MODULE_DIR="${WETDEM_MODULE_BUILD_DIR}"
  WETDEM_BUILD_CORE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
set_target_properties(wetdem_core PROPERTIES OUTPUT_NAME wetdem_core EXPORT_NAME core VERSION ${PROJECT_VERSION}
                                             SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
install(TARGETS wetdem_core EXPORT wetdemTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/wetdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/contactlaws/include/wetdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_BINARY_DIR}/generated/wetdem/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wetdem)
