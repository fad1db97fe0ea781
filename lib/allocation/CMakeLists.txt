omnindt_add_library(omnindt_allocation
  SOURCES AirframeGeometry.cpp TiltRotorEffectiveness.cpp TiltRotorAllocator.cpp
  DEPENDS Eigen3::Eigen)

omnindt_add_gtest(allocation_test
  SOURCES TiltRotorEffectiveness_test.cpp TiltRotorAllocator_test.cpp
  LIBS omnindt_allocation)
