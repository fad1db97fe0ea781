# The SITL speed benchmark links the whole flight stack through test/sitl's module table.
if(TARGET module_simulator AND TARGET module_commander AND TARGET module_estimator)
  omnindt_add_benchmark(sitl_bench SOURCES sitl_bench.cpp ${PROJECT_BINARY_DIR}/test/sitl/sitl_modules.cpp
    LIBS module_simulator module_tilt_allocator module_estimator module_omni_control module_commander
         module_flight_mode_manager module_rc_sim omnindt_parameters omnindt_uorb)
  target_include_directories(sitl_bench PRIVATE ${PROJECT_SOURCE_DIR}/test)
endif()
