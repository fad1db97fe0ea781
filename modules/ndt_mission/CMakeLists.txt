omnindt_add_module(ndt_mission SOURCES NdtMissionModule.cpp DEPENDS omnindt_ndt omnindt_inspection omnindt_sortie omnindt_armmod omnindt_ulog)

# Functional tests on the real bus in lockstep: the module against fake inputs (and the real
# ft_sensor for the tare command).
omnindt_add_gtest(ndt_mission_test ONE_PROCESS
  SOURCES NdtMissionModule_test.cpp
  LIBS module_ndt_mission module_ft_sensor
  LABELS ndt)
target_compile_definitions(ndt_mission_test PRIVATE OMNINDT_ARM_URDF="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf"
  OMNINDT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS")
