omnindt_add_module(battery_balancer SOURCES BatteryBalancerModule.cpp DEPENDS omnindt_arm)
target_compile_definitions(module_battery_balancer PRIVATE OMNINDT_ARM_URDF_DEFAULT="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")
