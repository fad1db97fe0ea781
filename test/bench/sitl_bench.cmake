# The SITL speed benchmark links the whole flight stack through test/sitl's module table.
if(TARGET omnindt_sitl_modules)
  omnindt_add_benchmark(sitl_bench SOURCES sitl_bench.cpp LIBS omnindt_sitl_modules)
  target_include_directories(sitl_bench PRIVATE ${PROJECT_SOURCE_DIR}/test)
endif()
