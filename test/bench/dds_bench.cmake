# DDS egress: the bridge against a bare Fast DDS writer of the same types, same run.
if(TARGET module_dds_bridge)
  omnindt_add_benchmark(dds_bench SOURCES dds_bench.cpp LIBS module_dds_bridge omnindt_dds_fastddsgen)
  target_include_directories(dds_bench PRIVATE ${PROJECT_SOURCE_DIR}/modules/dds_bridge)
  target_compile_definitions(dds_bench PRIVATE
    OMNINDT_DDS_BENCH_TOPICS="${CMAKE_CURRENT_SOURCE_DIR}/dds_bench_topics.yaml"
    OMNINDT_DDS_NETNS="${PROJECT_SOURCE_DIR}/test/support/dds_netns.sh")
endif()
