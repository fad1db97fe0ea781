# End-to-end DDS: the SITL image (build/bin/omnindt, real time) with its bridge, and companions as
# separate processes (ndt_monitor, test/dds/dds_peer), inside their own network namespace.
add_executable(dds_peer dds_peer.cpp)
target_link_libraries(dds_peer PRIVATE omnindt_dds omnindt_warnings)
target_compile_definitions(dds_peer PRIVATE OMNINDT_DDS_TOPICS="${PROJECT_SOURCE_DIR}/ROMFS/dds/dds_topics.yaml")
set_target_properties(dds_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
add_dependencies(omnindt_tests dds_peer ndt_monitor dds_plan_upload dds_echo omnindt omnindt-ulog)

set(_cases
  StatusRatesMeasurementsAndTrigger
  LateJoiningMonitorGetsTheLastMeasurements
  OffboardTrajectoryMovesTheVehicle
  InvalidInboundSamplesAreRefusedAndCounted
  StalledReaderDoesNotChangeControlTiming
  ReferenceMissionOverDds
  CompanionCommandStartsAMeasurementCycle
  PlanUploadStartAndRefusalsOverDds
  ThreeVehiclesOneDomainOneMonitor)
foreach(_c ${_cases})
  add_test(NAME dds_e2e.${_c}
    COMMAND ${PROJECT_SOURCE_DIR}/test/support/retry.sh 2
            ${PROJECT_SOURCE_DIR}/test/support/dds_netns.sh ${OMNINDT_PYTHON} -m unittest -v dds_e2e_test.E2E.test_${_c}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # RUN_SERIAL: real-time images must not share the 2 cores with timing-sensitive tests (theirs or ours).
  # retry.sh 2: one more attempt when a machine loaded by something else starves the image.
  omnindt_test_timeout(dds_e2e.${_c} 600)
  set_tests_properties(dds_e2e.${_c} PROPERTIES LABELS "dds;e2e" RUN_SERIAL TRUE
    ENVIRONMENT "OMNINDT_BIN=$<TARGET_FILE:omnindt>;NDT_MONITOR=$<TARGET_FILE:ndt_monitor>;DDS_PEER=$<TARGET_FILE:dds_peer>;DDS_PLAN_UPLOAD=$<TARGET_FILE:dds_plan_upload>;DDS_ECHO=$<TARGET_FILE:dds_echo>;OMNINDT_ULOG_BIN=$<TARGET_FILE:omnindt-ulog>;E2E_WORKDIR=${CMAKE_CURRENT_BINARY_DIR}/e2e")
endforeach()
