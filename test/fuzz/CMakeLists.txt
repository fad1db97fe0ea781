# libFuzzer targets, one per input surface (README "Fuzzing"): built only with -DOMNINDT_FUZZ=ON
# and clang (`make fuzz` does both in build-fuzz). Every executable lands in <build>/fuzz; the
# seed corpus of target <name> is test/fuzz/corpus/<name>/.
if(NOT OMNINDT_FUZZ)
  return()
endif()

add_custom_target(omnindt_fuzzers)

# omnindt_add_fuzzer(NAME SOURCES ... LIBS ...): NAME_fuzz, linked with the libFuzzer driver.
function(omnindt_add_fuzzer name)
  cmake_parse_arguments(A "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name}_fuzz ${A_SOURCES})
  target_link_libraries(${name}_fuzz PRIVATE ${A_LIBS} omnindt_warnings)
  target_include_directories(${name}_fuzz PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name}_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  add_dependencies(omnindt_fuzzers ${name}_fuzz)
endfunction()

find_package(ZLIB REQUIRED)  # the CRC-32 of a parameter file, to get past its check

omnindt_add_fuzzer(gauge_cygnus SOURCES gauge_cygnus_fuzz.cpp LIBS omnindt_echometer)
omnindt_add_fuzzer(param_file SOURCES param_file_fuzz.cpp LIBS omnindt_parameters ZLIB::ZLIB)
omnindt_add_fuzzer(urdf SOURCES urdf_fuzz.cpp LIBS omnindt_arm)
omnindt_add_fuzzer(shell SOURCES shell_fuzz.cpp LIBS omnindt_image)
omnindt_add_fuzzer(boot_script SOURCES boot_script_fuzz.cpp LIBS omnindt_image)
omnindt_add_fuzzer(rc_scenario SOURCES rc_scenario_fuzz.cpp LIBS module_rc_sim)
omnindt_add_fuzzer(sortie_plan SOURCES sortie_plan_fuzz.cpp LIBS omnindt_sortie)
omnindt_add_fuzzer(ulog_reader SOURCES ulog_reader_fuzz.cpp LIBS omnindt_ulog)
omnindt_add_fuzzer(dds_inbound SOURCES dds_inbound_fuzz.cpp LIBS omnindt_dds_types)

# The ULog and DDS seeds, written by the project's own writer and codecs (README "Fuzzing").
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE omnindt_ulog omnindt_dds_types omnindt_warnings)
target_compile_definitions(fuzz_make_seeds PRIVATE OMNINDT_DDS_TOPICS_FILE="${PROJECT_SOURCE_DIR}/ROMFS/dds/dds_topics.yaml")
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
# Seeds that are build output (a ULog, DDS samples) are written at build time into
# <build>/fuzz-seeds/<target>, which run_fuzzers.sh reads beside test/fuzz/corpus/<target>.
add_custom_target(fuzz_seeds
  COMMAND fuzz_make_seeds ${PROJECT_BINARY_DIR}/fuzz-seeds
  DEPENDS fuzz_make_seeds
  COMMENT "Writing the generated fuzz seeds into ${PROJECT_BINARY_DIR}/fuzz-seeds")
add_dependencies(omnindt_fuzzers fuzz_seeds)
