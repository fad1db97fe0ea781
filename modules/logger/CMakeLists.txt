omnindt_add_module(logger SOURCES Logger.cpp LoggerCore.cpp DEPENDS omnindt_ulog)
target_compile_definitions(module_logger PRIVATE
  OMNINDT_VERSION="${PROJECT_VERSION}" OMNINDT_LOGGER_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS")

omnindt_add_gtest(logger_test
  SOURCES logger_test.cpp
  LIBS module_logger
  ASAN_EXCLUDE ULogLogger.SlowDiskCausesDropoutsNotControlLoopDelays
  REASON "it bounds a real-time control loop's jitter (p99 < 25 ms at 250 Hz); under ASan on two shared cores p99 was 46 ms without any report")

# The image logs from boot: run it briefly, then read the file it wrote.
add_test(NAME logger_sitl_smoke
  COMMAND ${CMAKE_COMMAND} -DOMNINDT=$<TARGET_FILE:omnindt> -DULOG=$<TARGET_FILE:omnindt-ulog>
          -DPYTHON=${OMNINDT_PYTHON} -DPLOT=${PROJECT_SOURCE_DIR}/Tools/plot_flight/plot_flight.py
          -DWORKDIR=${CMAKE_CURRENT_BINARY_DIR}/sitl_smoke -P ${CMAKE_CURRENT_SOURCE_DIR}/sitl_smoke.cmake)
omnindt_test_timeout(logger_sitl_smoke 120)

add_test(NAME ulog_plot_flight
  COMMAND ${OMNINDT_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/Tools/plot_flight -p "*_test.py"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(ulog_plot_flight PROPERTIES ENVIRONMENT "OMNINDT_ULOG_BIN=$<TARGET_FILE:omnindt-ulog>")
