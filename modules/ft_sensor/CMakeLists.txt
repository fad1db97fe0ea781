omnindt_add_module(ft_sensor SOURCES FtSensor.cpp DEPENDS omnindt_arm)
target_compile_definitions(module_ft_sensor PRIVATE OMNINDT_ARM_URDF_DEFAULT="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")
