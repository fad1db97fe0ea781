# The SITL speed benchmark boots the board's image (all of rcS) in process.
if(TARGET omnindt_board_sitl)
  omnindt_add_benchmark(sitl_bench SOURCES sitl_bench.cpp LIBS omnindt_board_sitl)
  target_include_directories(sitl_bench PRIVATE ${PROJECT_SOURCE_DIR}/test)
endif()
