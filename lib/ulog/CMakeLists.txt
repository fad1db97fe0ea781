# ULog writer (buffered, non-blocking data path), reader, format collection, OMNI_INFO helper,
# and the omnindt-ulog command-line tool (source in Tools/ulog).
find_package(Threads REQUIRED)
omnindt_add_library(omnindt_ulog
  SOURCES ulog_writer.cpp ulog_reader.cpp ulog_formats.cpp log.cpp
  DEPENDS omnindt_uorb omnindt_platform omnindt_util Threads::Threads)

add_executable(omnindt-ulog ${PROJECT_SOURCE_DIR}/Tools/ulog/omnindt_ulog.cpp)
target_link_libraries(omnindt-ulog PRIVATE omnindt_ulog omnindt_warnings)
set_target_properties(omnindt-ulog PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

omnindt_add_gtest(ulog_test
  SOURCES ulog_test.cpp
  LIBS omnindt_ulog)

omnindt_add_benchmark(ulog_bench SOURCES ulog_bench.cpp LIBS omnindt_ulog)
target_include_directories(ulog_bench PRIVATE ${PROJECT_SOURCE_DIR}/test/bench)
set_target_properties(ulog_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
