omnindt_add_benchmark(allocation_bench SOURCES allocation_bench.cpp LIBS omnindt_allocation)
# The reference-mission case flies the stack once in process through test/sitl's module table.
if(TARGET omnindt_sitl_modules)
  target_link_libraries(allocation_bench PRIVATE omnindt_sitl_modules)
  target_compile_definitions(allocation_bench PRIVATE OMNINDT_BENCH_SITL
                                                      OMNINDT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
