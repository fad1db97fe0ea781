omnindt_add_library(omnindt_simulation
  SOURCES RigidBody.cpp VehicleParams.cpp VehicleModel.cpp Wind.cpp Imu.cpp VisualOdometry.cpp
  DEPENDS Eigen3::Eigen)

omnindt_add_gtest(simulation_test
  SOURCES RigidBody_test.cpp VehicleModel_test.cpp Wind_test.cpp Sensors_test.cpp
  LIBS omnindt_simulation)
