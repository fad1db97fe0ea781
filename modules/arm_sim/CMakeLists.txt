omnindt_add_module(arm_sim SOURCES ArmSim.cpp DEPENDS omnindt_arm)
target_compile_definitions(module_arm_sim PRIVATE OMNINDT_ARM_URDF_DEFAULT="${PROJECT_SOURCE_DIR}/ROMFS/urdf/ndt_arm.urdf")
