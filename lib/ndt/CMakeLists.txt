# The NDT inspection cycle (pure state machine) and its measurement statistics.
omnindt_add_library(omnindt_ndt
  SOURCES NdtMission.cpp MeasurementStats.cpp
  DEPENDS Eigen3::Eigen omnindt_inspection omnindt_util)

omnindt_add_gtest(ndt_test
  SOURCES NdtMission_test.cpp MeasurementStats_test.cpp
  LIBS omnindt_ndt
  LABELS ndt)
