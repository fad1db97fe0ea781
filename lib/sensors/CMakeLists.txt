# The IMU processing chain for control (IMU_* parameters): header-only.
omnindt_add_library(omnindt_sensors INTERFACE DEPENDS omnindt_filters Eigen3::Eigen)
omnindt_add_gtest(sensors_test SOURCES AngularVelocityFilter_test.cpp LIBS omnindt_sensors)
