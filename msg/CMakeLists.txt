# msg/*.msg is the only source of a topic's layout; Tools/msg/generate_msgs.py turns it into
# structs and topic metadata at build time (no manual step).
file(GLOB OMNINDT_MSG_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.msg)
set(_gen_dir ${PROJECT_BINARY_DIR}/generated/msg)
set(_outputs ${_gen_dir}/uorb_topics.cpp ${_gen_dir}/uorb/topics/uorb_topics.hpp)
foreach(_msg ${OMNINDT_MSG_FILES})
  get_filename_component(_stem ${_msg} NAME_WE)
  string(REGEX REPLACE "([a-z0-9])([A-Z])" "\\1_\\2" _snake ${_stem})
  string(REGEX REPLACE "([A-Z])([A-Z][a-z])" "\\1_\\2" _snake ${_snake})
  string(TOLOWER ${_snake} _snake)
  list(APPEND _outputs ${_gen_dir}/uorb/topics/${_snake}.hpp)
endforeach()
set(_generator ${PROJECT_SOURCE_DIR}/Tools/msg/generate_msgs.py)
add_custom_command(
  OUTPUT ${_outputs}
  COMMAND ${OMNINDT_PYTHON} ${_generator} --out ${_gen_dir} ${OMNINDT_MSG_FILES}
  DEPENDS ${_generator} ${OMNINDT_MSG_FILES}
  COMMENT "Generating uORB topics from ${CMAKE_CURRENT_SOURCE_DIR}"
  VERBATIM)
add_library(omnindt_msgs STATIC ${_gen_dir}/uorb_topics.cpp)
target_include_directories(omnindt_msgs PUBLIC ${_gen_dir} ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(omnindt_msgs PRIVATE omnindt_warnings)
set(OMNINDT_MSG_FILES ${OMNINDT_MSG_FILES} PARENT_SCOPE)

add_test(NAME msg_generator
  COMMAND ${OMNINDT_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/Tools/msg/test -p "*_test.py"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
