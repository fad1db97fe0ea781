omnindt_add_library(omnindt_simulation
  SOURCES RigidBody.cpp VehicleParams.cpp VehicleModel.cpp Wind.cpp
  DEPENDS Eigen3::Eigen)

omnindt_add_gtest(simulation_test
  SOURCES RigidBody_test.cpp VehicleModel_test.cpp
  LIBS omnindt_simulation)
