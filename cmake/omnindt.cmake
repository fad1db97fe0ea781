# Helpers shared by every CMakeLists.txt of the project.

# Warnings as errors for project code only; dependencies come in as SYSTEM includes.
add_library(omnindt_warnings INTERFACE)
target_compile_options(omnindt_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2 -Werror)
# clang (the fuzz build) flags glibc's NAN, a float constant, in every `double x{NAN}`; gcc does not.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(omnindt_warnings INTERFACE -Wno-double-promotion)
endif()

# OMNINDT_SKIP entries must be existing lib/<name> or modules/<name> folders.
function(omnindt_check_skip_list skip)
  foreach(_entry ${skip})
    if(NOT _entry MATCHES "^(lib|modules)/[^/]+$")
      message(FATAL_ERROR "OMNINDT_SKIP: '${_entry}' is not a folder path; write lib/${_entry} or modules/${_entry}")
    endif()
    if(NOT IS_DIRECTORY ${PROJECT_SOURCE_DIR}/${_entry})
      message(FATAL_ERROR "OMNINDT_SKIP: '${_entry}' names no folder of the project")
    endif()
    message(STATUS "OMNINDT_SKIP: ${_entry} is left out of the build")
  endforeach()
endfunction()

# Project targets (omnindt_*, module_*) a library or module depends on, with the folder that
# declared the dependency: checked once every folder is in (omnindt_check_project_dependencies).
function(omnindt_record_dependencies target deps)
  file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  foreach(_dep ${deps})
    if(_dep MATCHES "^(omnindt_|module_)")
      set_property(GLOBAL APPEND PROPERTY OMNINDT_PROJECT_DEPENDENCIES "${_rel}|${target}|${_dep}")
    endif()
  endforeach()
endfunction()

function(omnindt_check_project_dependencies)
  get_property(_edges GLOBAL PROPERTY OMNINDT_PROJECT_DEPENDENCIES)
  set(_errors "")
  foreach(_edge ${_edges})
    string(REPLACE "|" ";" _parts "${_edge}")
    list(GET _parts 0 _folder)
    list(GET _parts 1 _target)
    list(GET _parts 2 _dep)
    if(NOT TARGET ${_dep})
      string(APPEND _errors "\n  ${_folder} (${_target}) needs ${_dep}, which is not built")
    endif()
  endforeach()
  if(_errors)
    message(FATAL_ERROR "Missing project targets:${_errors}\n"
      "OMNINDT_SKIP='${OMNINDT_SKIP}' leaves out a folder these need: skip them too or build it.")
  endif()
endfunction()

# Scenario tests and benchmarks under test/ come after every library and module: one that
# needs a skipped target is left out with a message (tests inside lib/ and modules/ go with
# their folder).
function(omnindt_scenario_needs_skipped out libs)
  set(_missing "")
  file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  if(_rel MATCHES "^test(/|$)")
    foreach(_lib ${libs})
      if(_lib MATCHES "^(omnindt_|module_)" AND NOT TARGET ${_lib})
        list(APPEND _missing ${_lib})
      endif()
    endforeach()
  endif()
  set(${out} "${_missing}" PARENT_SCOPE)
endfunction()

# omnindt_add_library(NAME SOURCES ... [DEPENDS ...]): a pure library under lib/.
function(omnindt_add_library name)
  cmake_parse_arguments(A "INTERFACE" "" "SOURCES;DEPENDS" ${ARGN})
  omnindt_record_dependencies(${name} "${A_DEPENDS}")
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

# Per-test time limits are multiplied by OMNINDT_TIMEOUT_SCALE: a Debug + ASan build (OMNINDT_ASAN)
# runs several times slower. omnindt_add_gtest applies it; a test declared with add_test sets its
# limit with omnindt_test_timeout(TEST SECONDS), never with a bare TIMEOUT property.
if(OMNINDT_ASAN)
  set(OMNINDT_TIMEOUT_SCALE 6)
else()
  set(OMNINDT_TIMEOUT_SCALE 1)
endif()
function(omnindt_test_timeout test seconds)
  math(EXPR _scaled "${seconds} * ${OMNINDT_TIMEOUT_SCALE}")
  set_tests_properties(${test} PROPERTIES TIMEOUT ${_scaled})
endfunction()

# omnindt_add_gtest(NAME SOURCES ... [LIBS ...] [LABELS ...] [ONE_PROCESS] [ASAN_EXCLUDE <gtest
# patterns> REASON <why>]): a gtest executable registered with CTest one test case at a time
# (discovered when ctest runs, not at build time). ONE_PROCESS also runs the whole binary in one
# process, in shuffled order, as NAME.one_process: cases that share process-wide state (the bus,
# the parameter store) must not depend on which ran before them. ASAN_EXCLUDE leaves matching
# cases out of the ASan build's suite only, for a reason the sanitizer itself makes untrue (e.g. a
# real-time latency bound); REASON is required.
function(omnindt_add_gtest name)
  cmake_parse_arguments(A "ONE_PROCESS" "TIMEOUT;REASON" "SOURCES;LIBS;LABELS;ASAN_EXCLUDE" ${ARGN})
  omnindt_scenario_needs_skipped(_missing "${A_LIBS}")
  if(_missing)
    message(STATUS "${name} left out: it needs ${_missing} (OMNINDT_SKIP)")
    return()
  endif()
  if(A_ASAN_EXCLUDE AND NOT A_REASON)
    message(FATAL_ERROR "${name}: ASAN_EXCLUDE needs a REASON")
  endif()
  set(_filter "")
  if(OMNINDT_ASAN AND A_ASAN_EXCLUDE)
    list(JOIN A_ASAN_EXCLUDE ":" _patterns)
    set(_filter TEST_FILTER "-${_patterns}")
    message(STATUS "${name}: ${_patterns} left out of the ASan suite: ${A_REASON}")
  endif()
  add_executable(${name} ${A_SOURCES})
  target_link_libraries(${name} PRIVATE ${A_LIBS} GTest::gtest GTest::gmock GTest::gtest_main omnindt_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/test)
  target_compile_definitions(${name} PRIVATE OMNINDT_TEST_RUN_DIR="${PROJECT_BINARY_DIR}/test-runs")
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 120)
  endif()
  math(EXPR A_TIMEOUT "${A_TIMEOUT} * ${OMNINDT_TIMEOUT_SCALE}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST ${_filter}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES TIMEOUT ${A_TIMEOUT} LABELS "${A_LABELS}")
  if(A_ONE_PROCESS)
    set(_one_process_filter "")
    if(_filter)
      set(_one_process_filter "--gtest_filter=-${_patterns}")
    endif()
    add_test(NAME ${name}.one_process COMMAND ${name} --gtest_shuffle ${_one_process_filter}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(${name}.one_process PROPERTIES TIMEOUT ${A_TIMEOUT} LABELS "${A_LABELS}")
  endif()
  add_dependencies(omnindt_tests ${name})
endfunction()

# omnindt_add_benchmark(NAME SOURCES ... [LIBS ...]): a Google Benchmark executable for `make bench`.
function(omnindt_add_benchmark name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  omnindt_scenario_needs_skipped(_missing "${A_LIBS}")
  if(_missing)
    message(STATUS "${name} left out: it needs ${_missing} (OMNINDT_SKIP)")
    return()
  endif()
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
  omnindt_record_dependencies(module_${name} "${A_DEPENDS}")
  add_library(module_${name} STATIC ${A_SOURCES})
  target_include_directories(module_${name} PUBLIC ${PROJECT_SOURCE_DIR}/modules ${PROJECT_SOURCE_DIR}/lib)
  target_link_libraries(module_${name} PUBLIC omnindt_platform omnindt_uorb omnindt_parameters ${A_DEPENDS}
                        PRIVATE omnindt_warnings)
endfunction()

# omnindt_dds_netns(TARGET): a gtest that uses DDS runs in its own network namespace
# (test/support/dds_netns.sh), as ../shared/DESIGN.md section 3 asks; each test uses its own
# domain ids. The emulator property wraps both test discovery and every test case.
function(omnindt_dds_netns target)
  set_target_properties(${target} PROPERTIES CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/test/support/dds_netns.sh)
endfunction()

# omnindt_uses_std_regex(FILES ...): sources that build a std::regex. With -fsanitize=address at
# -O1, GCC 12 reports libstdc++'s own regex state as maybe uninitialized (a false positive, GCC
# bug 105616), which -Werror turns into a failed ASan build; only these files, only there, lose
# that warning.
function(omnindt_uses_std_regex)
  if(OMNINDT_ASAN AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set_source_files_properties(${ARGN} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
      PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
  endif()
endfunction()
