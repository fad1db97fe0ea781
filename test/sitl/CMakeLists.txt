# SITL scenarios: whole flights in lockstep with pass/fail metrics.
set(_mods simulator tilt_allocator omni_control estimator commander flight_mode_manager rc_sim
  arm_sim ft_sensor arm_controller battery_balancer)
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
omnindt_add_gtest(sitl_flight_test
  SOURCES flight_test.cpp mission_test.cpp ${CMAKE_CURRENT_BINARY_DIR}/sitl_modules.cpp
  LIBS ${_libs} omnindt_parameters omnindt_uorb Eigen3::Eigen
  TIMEOUT 600)

# Arm interaction scenarios (arm_sim + ft_sensor + arm_controller + battery_balancer).
omnindt_add_gtest(sitl_arm_test
  SOURCES arm_test.cpp ${CMAKE_CURRENT_BINARY_DIR}/sitl_modules.cpp
  LIBS ${_libs} omnindt_arm omnindt_parameters omnindt_uorb Eigen3::Eigen
  TIMEOUT 900)
target_compile_definitions(sitl_arm_test PRIVATE OMNINDT_ARM_URDF="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")
