omnindt_add_module(commander SOURCES Commander.cpp DEPENDS omnindt_commander omnindt_armmod omnindt_ulog)
# Functional tests on the real bus in lockstep: the commander alone, and commander +
# flight_mode_manager + rc_sim playing scenarios against a fake estimate.
omnindt_add_gtest(commander_test ONE_PROCESS
  SOURCES Commander_test.cpp
  LIBS module_commander module_flight_mode_manager module_rc_sim)
