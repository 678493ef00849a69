# Protocols: one module per protocol, loaded by name at run time.
add_library(wetdem_protocol_support STATIC support/support.cpp)
target_include_directories(wetdem_protocol_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(wetdem_protocol_support PUBLIC wetdem_core)

wetdem_add_module(protocol dynamics SOURCES dynamics/dynamics.cpp LIBRARIES wetdem_protocol_support)
