# GoogleTest suite: `ctest --test-dir build` (see README).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(wetdem_test_support STATIC support/test_support.cpp support/cli.cpp support/memory_context.cpp
            support/glass_packing.cpp)
target_include_directories(wetdem_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(wetdem_test_support PUBLIC wetdem_run GTest::gtest)
target_compile_definitions(wetdem_test_support PUBLIC
  WETDEM_TEST_MODULE_DIR="${WETDEM_MODULE_BUILD_DIR}"
  WETDEM_TEST_BINARY="$<TARGET_FILE:wetdem>"
  WETDEM_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  WETDEM_TEST_BUILD_DIR="${CMAKE_BINARY_DIR}")

# Every tests/test_*.cpp is one test program; tests are discovered per case.
file(GLOB WETDEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${WETDEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE wetdem_test_support GTest::gtest_main Threads::Threads)
  # modules and the CLI must be built before the tests run
  get_property(mods GLOBAL PROPERTY WETDEM_MODULE_TARGETS)
  add_dependencies(${name} wetdem ${mods})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
target_link_libraries(test_hard_sphere_gas PRIVATE wetdem_hard_sphere_gas)

# Broken modules for the loader tests, in their own folder (never on the real search path).
set(WETDEM_TEST_BAD_MODULE_DIR ${CMAKE_BINARY_DIR}/tests/bad_modules)
foreach(bad no_entry bad_abi misnamed)
  add_library(wetdem_law_${bad} MODULE modules/${bad}.cpp)
  target_link_libraries(wetdem_law_${bad} PRIVATE wetdem_core)
  set_target_properties(wetdem_law_${bad} PROPERTIES PREFIX "" SUFFIX ".so"
                        LIBRARY_OUTPUT_DIRECTORY ${WETDEM_TEST_BAD_MODULE_DIR})
  add_dependencies(test_modules wetdem_law_${bad})
endforeach()
add_library(wetdem_integrator_picky MODULE modules/picky.cpp)
target_link_libraries(wetdem_integrator_picky PRIVATE wetdem_core)
set_target_properties(wetdem_integrator_picky PROPERTIES PREFIX "" SUFFIX ".so"
                      LIBRARY_OUTPUT_DIRECTORY ${WETDEM_TEST_BAD_MODULE_DIR})
add_dependencies(test_recipe wetdem_integrator_picky)
target_compile_definitions(test_modules PRIVATE WETDEM_TEST_BAD_MODULE_DIR="${WETDEM_TEST_BAD_MODULE_DIR}")
target_compile_definitions(test_recipe PRIVATE WETDEM_TEST_BAD_MODULE_DIR="${WETDEM_TEST_BAD_MODULE_DIR}")
target_link_libraries(test_protocols PRIVATE wetdem_protocol_support)
target_link_libraries(test_rattlers PRIVATE wetdem_protocol_support)
target_link_libraries(test_triaxial PRIVATE wetdem_protocol_support)

# The recipe mutation fuzzer (fuzz/recipe_fuzz.cpp): every shipped recipe mutated, through the CLI, from a
# fixed seed; at most 90 s, each case within a few seconds (more under the sanitizers).
add_executable(recipe_fuzz fuzz/recipe_fuzz.cpp)
target_link_libraries(recipe_fuzz PRIVATE wetdem_core nlohmann_json::nlohmann_json)
get_property(mods GLOBAL PROPERTY WETDEM_MODULE_TARGETS)
add_dependencies(recipe_fuzz wetdem ${mods})
if(WETDEM_SANITIZE OR WETDEM_TSAN)
  set(WETDEM_FUZZ_CASE_SECONDS 30)
else()
  set(WETDEM_FUZZ_CASE_SECONDS 5)
endif()
add_test(NAME recipe_fuzz COMMAND recipe_fuzz --wetdem $<TARGET_FILE:wetdem> --recipes ${CMAKE_SOURCE_DIR}/recipes
                                  --seed 1 --cases 600 --budget 90 --timeout ${WETDEM_FUZZ_CASE_SECONDS})
set_tests_properties(recipe_fuzz PROPERTIES TIMEOUT 300)
