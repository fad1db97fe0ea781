# SITL scenarios: whole flights in lockstep with pass/fail metrics, booting the board's image
# (boards/sitl: the same module table, rcS and airframe as the executable).
omnindt_add_gtest(sitl_flight_test
  SOURCES flight_test.cpp mission_test.cpp
  LIBS omnindt_board_sitl omnindt_ulog
  TIMEOUT 900)

# Arm interaction scenarios (arm_sim + ft_sensor + arm_controller + battery_balancer).
omnindt_add_gtest(sitl_arm_test
  SOURCES arm_test.cpp
  LIBS omnindt_board_sitl omnindt_arm omnindt_ulog
  TIMEOUT 1200)
target_compile_definitions(sitl_arm_test PRIVATE OMNINDT_ARM_URDF="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")

# The thickness gauge chain (gauge_sim -> pty -> echometer) with a stand-in for the contact truth.
omnindt_add_gtest(sitl_gauge_test
  SOURCES gauge_test.cpp
  LIBS omnindt_board_sitl
  TIMEOUT 300)

# The NDT mission: the reference experiment and every abort path, as the image boots.
omnindt_add_gtest(sitl_ndt_test
  SOURCES ndt_test.cpp
  LIBS omnindt_board_sitl omnindt_ulog
  TIMEOUT 900)

# The README's example of a scenario test (ROMFS/scenarios/hover_turn.scenario).
omnindt_add_gtest(sitl_howto_test SOURCES howto_test.cpp LIBS omnindt_board_sitl omnindt_ulog TIMEOUT 300)

# The autonomous inspection sortie (issue 12): the bundled plan in its world, as the image boots.
# Each flight takes 5-20 s of wall time; lockstep, so not timing sensitive (no need to run serially).
omnindt_add_gtest(sitl_sortie_test
  SOURCES sortie_test.cpp
  LIBS omnindt_board_sitl omnindt_ulog omnindt_sortie
  TIMEOUT 900)
target_compile_definitions(sitl_sortie_test PRIVATE OMNINDT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS")

# Failsafes that end (issue 13): a chain module stopped in flight, all rotors failed, vision lost.
omnindt_add_gtest(sitl_failsafe_test SOURCES failsafe_test.cpp LIBS omnindt_board_sitl omnindt_ulog TIMEOUT 600)

# The fault matrix (issue 13): one fault in one phase of the reference flight per row, expected
# outcome and the safety properties asserted on each. ctest runs the Fast rows; `make fault-matrix`
# runs every row (DISABLED_Full, ~35 flights) and prints the table.
omnindt_add_gtest(sitl_fault_matrix_test SOURCES fault_matrix_test.cpp LIBS omnindt_board_sitl omnindt_ulog omnindt_inspection TIMEOUT 600)

# Durability (issue 13): the image process SIGKILLed during a measurement, then restarted.
omnindt_add_gtest(sitl_durability_test SOURCES durability_test.cpp LIBS omnindt_inspection omnindt_ulog TIMEOUT 300)
target_compile_definitions(sitl_durability_test PRIVATE OMNINDT_IMAGE="$<TARGET_FILE:omnindt>"
                                                        OMNINDT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS")
add_dependencies(sitl_durability_test omnindt)

# Soak (issue 13): an hour of flight with random faults in the omnindt process; `make soak`.
omnindt_add_gtest(sitl_soak_test SOURCES soak_test.cpp LIBS omnindt_ulog TIMEOUT 1800)
target_compile_definitions(sitl_soak_test PRIVATE OMNINDT_IMAGE="$<TARGET_FILE:omnindt>"
                                                  OMNINDT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS")
add_dependencies(sitl_soak_test omnindt)
