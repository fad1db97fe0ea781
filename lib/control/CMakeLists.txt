# Flight control laws of a fully actuated vehicle (position, velocity, attitude, rate).
omnindt_add_library(omnindt_control SOURCES OmniControl.cpp SetpointHandler.cpp DEPENDS Eigen3::Eigen omnindt_filters)
omnindt_add_gtest(control_test SOURCES OmniControl_test.cpp SetpointHandler_test.cpp LIBS omnindt_control)
