omnindt_add_library(omnindt_allocation
  SOURCES AirframeGeometry.cpp TiltRotorEffectiveness.cpp TiltRotorAllocator.cpp ServoHealthMonitor.cpp
  DEPENDS Eigen3::Eigen omnindt_util)

omnindt_add_gtest(allocation_test
  SOURCES TiltRotorEffectiveness_test.cpp TiltRotorAllocator_test.cpp NoAllocation_test.cpp DualActiveSetQp_test.cpp
  LIBS omnindt_allocation)
omnindt_add_gtest(servo_monitor_test SOURCES ServoHealthMonitor_test.cpp LIBS omnindt_allocation)
# NoAllocation_test counts every heap call made from the objects of this binary.
target_link_options(allocation_test PRIVATE "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc")
