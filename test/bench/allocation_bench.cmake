omnindt_add_benchmark(allocation_bench SOURCES allocation_bench.cpp LIBS omnindt_allocation)
# The reference-mission case flies the board's image once in process (as sitl_bench does).
if(TARGET omnindt_board_sitl)
  target_link_libraries(allocation_bench PRIVATE omnindt_board_sitl)
  target_compile_definitions(allocation_bench PRIVATE OMNINDT_BENCH_SITL)
endif()
