# SITL scenarios: whole flights in lockstep with pass/fail metrics.
set(_mods simulator tilt_allocator omni_control estimator commander flight_mode_manager rc_sim
  arm_sim ft_sensor arm_controller battery_balancer gauge_sim echometer ndt_mission)
set(_decls "")
set(_calls "")
set(_libs "")
foreach(_m ${_mods} ${OMNINDT_SITL_EXTRA_MODULES})
  if(TARGET module_${_m})
    string(APPEND _decls "void register_module_${_m}(platform::ModuleRegistry &, platform::Shell &);\n")
    string(APPEND _calls "  register_module_${_m}(r, s);\n")
    list(APPEND _libs module_${_m})
  endif()
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/sitl_modules.cpp CONTENT "#include \"platform/module.hpp\"
${_decls}
void register_sitl_modules(platform::ModuleRegistry &r, platform::Shell &s) {
${_calls}}
")
# The SITL module table as one library, for the scenarios and the SITL benchmark.
add_library(omnindt_sitl_modules STATIC ${CMAKE_CURRENT_BINARY_DIR}/sitl_modules.cpp)
target_link_libraries(omnindt_sitl_modules PUBLIC ${_libs} omnindt_parameters omnindt_uorb Eigen3::Eigen)

omnindt_add_gtest(sitl_flight_test
  SOURCES flight_test.cpp mission_test.cpp
  LIBS omnindt_sitl_modules
  TIMEOUT 600)

# Arm interaction scenarios (arm_sim + ft_sensor + arm_controller + battery_balancer).
omnindt_add_gtest(sitl_arm_test
  SOURCES arm_test.cpp
  LIBS omnindt_sitl_modules omnindt_arm
  TIMEOUT 900)
target_compile_definitions(sitl_arm_test PRIVATE OMNINDT_ARM_URDF="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")

# The thickness gauge chain (gauge_sim -> pty -> echometer) with a stand-in for the contact truth.
omnindt_add_gtest(sitl_gauge_test
  SOURCES gauge_test.cpp
  LIBS omnindt_sitl_modules
  TIMEOUT 300)
