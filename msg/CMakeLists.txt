# msg/*.msg is the only source of a topic's layout; Tools/msg/generate_msgs.py turns it into
# structs and topic metadata at build time (no manual step). The same run writes the DDS side:
# IDL in rosidl layout (build/idl/<package>/msg/<Name>.idl) for omnindt_msgs and for the px4_msgs
# wire layouts in msg/px4_msgs, the bridge's type table (lib/dds), and the ROS 2 package
# build/ros2/omnindt_msgs.
file(GLOB OMNINDT_MSG_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.msg)
file(GLOB OMNINDT_PX4_MSG_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/px4_msgs/*.msg)
set(_gen_dir ${PROJECT_BINARY_DIR}/generated/msg)
set(OMNINDT_IDL_DIR ${PROJECT_BINARY_DIR}/idl)
set(OMNINDT_ROS_PACKAGE_DIR ${PROJECT_BINARY_DIR}/ros2)
set(OMNINDT_DDS_TABLE ${PROJECT_BINARY_DIR}/generated/dds/dds_type_table.cpp)
set(_outputs ${_gen_dir}/uorb_topics.cpp ${_gen_dir}/uorb/topics/uorb_topics.hpp ${OMNINDT_DDS_TABLE}
  ${OMNINDT_ROS_PACKAGE_DIR}/omnindt_msgs/package.xml ${OMNINDT_ROS_PACKAGE_DIR}/omnindt_msgs/CMakeLists.txt)
set(OMNINDT_IDL_OMNINDT "")
set(OMNINDT_IDL_PX4 "")
set(OMNINDT_MSG_NAMES "")
foreach(_msg ${OMNINDT_MSG_FILES})
  get_filename_component(_stem ${_msg} NAME_WE)
  string(REGEX REPLACE "([a-z0-9])([A-Z])" "\\1_\\2" _snake ${_stem})
  string(REGEX REPLACE "([A-Z])([A-Z][a-z])" "\\1_\\2" _snake ${_snake})
  string(TOLOWER ${_snake} _snake)
  list(APPEND _outputs ${_gen_dir}/uorb/topics/${_snake}.hpp ${OMNINDT_ROS_PACKAGE_DIR}/omnindt_msgs/msg/${_stem}.msg)
  list(APPEND OMNINDT_IDL_OMNINDT ${OMNINDT_IDL_DIR}/omnindt_msgs/msg/${_stem}.idl)
  list(APPEND OMNINDT_MSG_NAMES ${_stem})
endforeach()
set(OMNINDT_PX4_MSG_NAMES "")
foreach(_msg ${OMNINDT_PX4_MSG_FILES})
  get_filename_component(_stem ${_msg} NAME_WE)
  list(APPEND OMNINDT_IDL_PX4 ${OMNINDT_IDL_DIR}/px4_msgs/msg/${_stem}.idl)
  list(APPEND OMNINDT_PX4_MSG_NAMES ${_stem})
endforeach()
list(APPEND _outputs ${OMNINDT_IDL_OMNINDT} ${OMNINDT_IDL_PX4})
set(_generator ${PROJECT_SOURCE_DIR}/Tools/msg/generate_msgs.py)
add_custom_command(
  OUTPUT ${_outputs}
  COMMAND ${OMNINDT_PYTHON} ${_generator} --out ${_gen_dir}
          --px4-msgs ${CMAKE_CURRENT_SOURCE_DIR}/px4_msgs --idl-out ${OMNINDT_IDL_DIR}
          --dds-out ${PROJECT_BINARY_DIR}/generated/dds --ros-package ${OMNINDT_ROS_PACKAGE_DIR}
          --version ${PROJECT_VERSION} ${OMNINDT_MSG_FILES}
  DEPENDS ${_generator} ${PROJECT_SOURCE_DIR}/Tools/msg/interfaces.py ${OMNINDT_MSG_FILES} ${OMNINDT_PX4_MSG_FILES}
  COMMENT "Generating uORB topics, IDL, the DDS type table and the ROS 2 package from ${CMAKE_CURRENT_SOURCE_DIR}"
  VERBATIM)
add_library(omnindt_msgs STATIC ${_gen_dir}/uorb_topics.cpp)
target_include_directories(omnindt_msgs PUBLIC ${_gen_dir} ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(omnindt_msgs PRIVATE omnindt_warnings)
add_custom_target(omnindt_interfaces DEPENDS ${_outputs})
# The generator's outputs are a source of omnindt_msgs too: without this order a parallel build
# runs the generator twice at once (once per target) and the two race on the same .tmp files.
add_dependencies(omnindt_msgs omnindt_interfaces)
foreach(_v OMNINDT_MSG_FILES OMNINDT_PX4_MSG_FILES OMNINDT_IDL_DIR OMNINDT_IDL_OMNINDT OMNINDT_IDL_PX4
        OMNINDT_MSG_NAMES OMNINDT_PX4_MSG_NAMES OMNINDT_DDS_TABLE OMNINDT_ROS_PACKAGE_DIR)
  set(${_v} ${${_v}} PARENT_SCOPE)
endforeach()

add_test(NAME msg_generator
  COMMAND ${OMNINDT_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/Tools/msg/test -p "*_test.py"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(msg_generator PROPERTIES
  ENVIRONMENT "OMNINDT_ROS_PACKAGE=${OMNINDT_ROS_PACKAGE_DIR}/omnindt_msgs;OMNINDT_MSG_DIR=${CMAKE_CURRENT_SOURCE_DIR}")
