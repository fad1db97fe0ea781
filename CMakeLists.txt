cmake_minimum_required(VERSION 3.22)
project(omnindt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(OMNINDT_TSAN "Build with ThreadSanitizer" OFF)
if(OMNINDT_TSAN)
  add_compile_options(-fsanitize=thread -g -O1)
  add_link_options(-fsanitize=thread)
endif()
# AddressSanitizer (leaks included) and UndefinedBehaviorSanitizer, float-cast-overflow too (not
# in -fsanitize=undefined); any report fails the test (no recovery). `make asan` runs the suite.
option(OMNINDT_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(OMNINDT_ASAN)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# libFuzzer targets (test/fuzz, `make fuzz`): clang only. Every project file gets the fuzzer's
# coverage instrumentation plus ASan and UBSan (float-cast-overflow too), no recovery, so that a
# report in any library stops the fuzzer with a reproducer; only the fuzz targets link the driver.
option(OMNINDT_FUZZ "Build the libFuzzer targets under test/fuzz (clang)" OFF)
if(OMNINDT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "OMNINDT_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ in a build tree of its own")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Generators run with Debian's interpreter when present: Tools/setup.sh guarantees it has PyYAML,
# whereas a python3 found first on PATH (pyenv, venv) may not.
find_program(OMNINDT_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT OMNINDT_PYTHON)
  find_program(OMNINDT_PYTHON NAMES python3 REQUIRED)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(urdfdom REQUIRED)
find_package(orocos_kdl REQUIRED)
include(GoogleTest)

add_custom_target(omnindt_tests)
add_custom_target(omnindt_benchmarks)
include(cmake/omnindt.cmake)
enable_testing()

# OMNINDT_SKIP leaves folders out of the build (their module.yaml too), e.g. one under
# construction. Entries are paths, `lib/<name>` or `modules/<name>`: the two trees share names
# (lib/ndt and modules/ndt_mission, lib/simulation and the simulator modules).
set(OMNINDT_SKIP "" CACHE STRING "folders to leave out of the build, as lib/<name> or modules/<name>")
omnindt_check_skip_list("${OMNINDT_SKIP}")

# Generated message and parameter code comes first: everything else builds on it.
foreach(_gen msg Tools/params)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${_gen}/CMakeLists.txt)
    add_subdirectory(${_gen})
  endif()
endforeach()

# Every library and module folder with a CMakeLists.txt takes part; the board decides which
# modules the image starts.
file(GLOB _lib_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/*)
file(GLOB _module_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/modules/*)
foreach(_dir ${_lib_dirs} ${_module_dirs})
  file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR} ${_dir})
  if(EXISTS ${_dir}/CMakeLists.txt AND NOT _rel IN_LIST OMNINDT_SKIP)
    add_subdirectory(${_dir})
  endif()
endforeach()
# A skipped folder that others still need fails here, naming both, rather than at link time.
omnindt_check_project_dependencies()

if(EXISTS ${PROJECT_SOURCE_DIR}/boards/sitl/CMakeLists.txt)
  add_subdirectory(boards/sitl)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
