# `make bench`: each benchmark binary prints its figures and their ratios to a baseline
# measured in the same run.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
omnindt_add_benchmark(uorb_bench SOURCES uorb_bench.cpp LIBS omnindt_uorb)
file(GLOB _more CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_f ${_more})
  include(${_f})
endforeach()
