# Commander law (arming checks, modes, failsafes, land detector) and the flight-mode setpoint
# generator (sticks -> jerk-limited trajectory, hold, takeoff, land, descend, offboard
# pass-through). Pure: no bus, no clock; time comes in with the inputs.
omnindt_add_library(omnindt_commander
  SOURCES StateMachine.cpp LandDetector.cpp JerkLimitedAxis.cpp SetpointGenerator.cpp
  DEPENDS omnindt_util)

omnindt_add_gtest(commander_lib_test
  SOURCES StateMachine_test.cpp JerkLimitedAxis_test.cpp SetpointGenerator_test.cpp
  LIBS omnindt_commander)
