omnindt_add_library(omnindt_simulation
  SOURCES RigidBody.cpp VehicleParams.cpp VehicleModel.cpp Wind.cpp Imu.cpp VisualOdometry.cpp ArmPlant.cpp
          GaugeSim.cpp SensorFaults.cpp ServoFeedback.cpp
  DEPENDS Eigen3::Eigen omnindt_vehicle omnindt_arm omnindt_util)

omnindt_add_gtest(simulation_test
  SOURCES RigidBody_test.cpp VehicleModel_test.cpp Wind_test.cpp Sensors_test.cpp GaugeSim_test.cpp
          Faults_test.cpp ServoFeedback_test.cpp
  LIBS omnindt_simulation LABELS simulation)

# Separate binary: it replaces the global operator new to count allocations.
omnindt_add_gtest(simulation_alloc_test SOURCES StepAllocation_test.cpp LIBS omnindt_simulation LABELS simulation)

omnindt_add_benchmark(simulation_bench SOURCES Simulation_bench.cpp LIBS omnindt_simulation)
target_compile_definitions(simulation_test PRIVATE OMNINDT_ARM_URDF="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")
