# Files and formats: CSV, checkpoints, VTU/PVD, extended XYZ, PNG plots.
add_library(wetdem_io SHARED
  src/files.cpp
  src/checkpoint.cpp
  src/snapshot_vtk.cpp
  src/snapshot_xyz.cpp
  src/csv.cpp
  src/snapshot_lammps.cpp
  src/plot.cpp
)
add_library(wetdem::io ALIAS wetdem_io)
target_include_directories(wetdem_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(wetdem_io PUBLIC wetdem_core nlohmann_json::nlohmann_json)
set_target_properties(wetdem_io PROPERTIES EXPORT_NAME io VERSION ${PROJECT_VERSION}
                                           SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
install(TARGETS wetdem_io EXPORT wetdemTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/wetdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
