omnindt_add_module(arm_controller SOURCES ArmController.cpp DEPENDS omnindt_arm)
target_compile_definitions(module_arm_controller PRIVATE OMNINDT_ARM_URDF_DEFAULT="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")
