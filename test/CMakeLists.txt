# Integration scenarios and benchmarks (benchmarks last: some link the scenarios' module table).
file(GLOB _scenario_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir ${_scenario_dirs})
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt AND NOT _dir MATCHES "/bench$")
    add_subdirectory(${_dir})
  endif()
endforeach()
add_subdirectory(bench)
