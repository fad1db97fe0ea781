# The vehicle description (VEH_* parameters, module.yaml): one source for the allocator, the
# controller, the simulator and the arm modules.
omnindt_add_library(omnindt_vehicle
  SOURCES VehicleDescription.cpp
  DEPENDS omnindt_allocation omnindt_util Eigen3::Eigen)

omnindt_add_gtest(vehicle_test SOURCES VehicleDescription_test.cpp LIBS omnindt_vehicle)
