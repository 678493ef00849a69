# wetdem_add_module(<kind> <name> SOURCES <files...> [LIBRARIES <libs...>])
#   kind: law | protocol | integrator
# Builds the shared library wetdem_<kind>_<name>.so that `wetdem` loads at run
# time by name.  Used in-tree (contactlaws/, protocols/) and by out-of-tree
# modules after find_package(wetdem) (see examples/custom_law).
function(wetdem_add_module kind name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  set(target wetdem_${kind}_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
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
