omnindt_add_library(omnindt_arm
  SOURCES ArmModel.cpp InteractionController.cpp FtProcessor.cpp BatteryBalancer.cpp ContactBaseOffset.cpp
  DEPENDS Eigen3::Eigen urdfdom::urdfdom_model tinyxml omnindt_util)

# KDL is the oracle of the kinematics tests only (never linked into flight code).
omnindt_add_gtest(arm_test
  SOURCES ArmModel_test.cpp InteractionController_test.cpp FtProcessor_test.cpp BatteryBalancer_test.cpp
          AllocationCounter_test.cpp ContactBaseOffset_test.cpp
  LIBS omnindt_arm orocos-kdl Eigen3::Eigen urdfdom::urdfdom_model
  LABELS arm)
target_compile_definitions(arm_test PRIVATE
  OMNINDT_ARM_URDF="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf"
  OMNINDT_ARM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test_data")

omnindt_add_benchmark(arm_bench SOURCES ArmController_bench.cpp LIBS omnindt_arm orocos-kdl Eigen3::Eigen urdfdom::urdfdom_model)
target_compile_definitions(arm_bench PRIVATE OMNINDT_ARM_URDF="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")
