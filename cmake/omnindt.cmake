# Helpers shared by every CMakeLists.txt of the project.

# Warnings as errors for project code only; dependencies come in as SYSTEM includes.
add_library(omnindt_warnings INTERFACE)
target_compile_options(omnindt_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2 -Werror)

# omnindt_add_library(NAME SOURCES ... [DEPENDS ...]): a pure library under lib/.
function(omnindt_add_library name)
  cmake_parse_arguments(A "INTERFACE" "" "SOURCES;DEPENDS" ${ARGN})
  if(A_INTERFACE OR NOT A_SOURCES)
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
    target_link_libraries(${name} INTERFACE ${A_DEPENDS})
  else()
    add_library(${name} STATIC ${A_SOURCES})
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
    target_link_libraries(${name} PUBLIC ${A_DEPENDS} PRIVATE omnindt_warnings)
  endif()
endfunction()

# omnindt_add_gtest(NAME SOURCES ... [LIBS ...] [LABELS ...]): a gtest executable registered
# with CTest one test case at a time (discovered when ctest runs, not at build time).
function(omnindt_add_gtest name)
  cmake_parse_arguments(A "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} GTest::gtest GTest::gmock GTest::gtest_main omnindt_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_compile_definitions(${name} PRIVATE OMNINDT_TEST_RUN_DIR="${PROJECT_BINARY_DIR}/test-runs")
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES TIMEOUT ${A_TIMEOUT} LABELS "${A_LABELS}")
  add_dependencies(omnindt_tests ${name})
endfunction()

# omnindt_add_benchmark(NAME SOURCES ... [LIBS ...]): a Google Benchmark executable for `make bench`.
function(omnindt_add_benchmark name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} benchmark::benchmark omnindt_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test/bench)
  # Every benchmark lands in build/bench, wherever it is declared: `make bench` runs them all.
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
  add_dependencies(omnindt_benchmarks ${name})
  set_property(GLOBAL APPEND PROPERTY OMNINDT_BENCHMARKS ${name})
endfunction()

# omnindt_add_module(NAME SOURCES ... [DEPENDS ...]): a module under modules/. The module's code
# defines `void register_module_<NAME>(platform::ModuleRegistry &, platform::Shell &)`; boards
# list module names and the image calls those functions at boot.
function(omnindt_add_module name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPENDS" ${ARGN})
  add_library(module_${name} STATIC ${A_SOURCES})
  target_include_directories(module_${name} PUBLIC ${PROJECT_SOURCE_DIR}/modules ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(module_${name} PUBLIC omnindt_platform omnindt_uorb omnindt_parameters ${A_DEPENDS}
                        PRIVATE omnindt_warnings)
endfunction()
