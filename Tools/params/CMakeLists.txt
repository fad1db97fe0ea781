# Parameters are declared in module.yaml beside each module (and lib/parameters/module.yaml
# for the system ones) and generated into one typed table.
file(GLOB OMNINDT_PARAM_YAML CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/modules/*/module.yaml ${PROJECT_SOURCE_DIR}/lib/*/module.yaml)
foreach(_yaml ${OMNINDT_PARAM_YAML})
  get_filename_component(_dir ${_yaml} DIRECTORY)
  file(RELATIVE_PATH _rel ${PROJECT_SOURCE_DIR} ${_dir})
  if(_rel IN_LIST OMNINDT_SKIP)
    list(REMOVE_ITEM OMNINDT_PARAM_YAML ${_yaml})
  endif()
endforeach()
set(_gen_dir ${PROJECT_BINARY_DIR}/generated/params)
set(_generator ${CMAKE_CURRENT_SOURCE_DIR}/generate_params.py)
add_custom_command(
  OUTPUT ${_gen_dir}/param_table.cpp ${_gen_dir}/parameters/param_table.hpp
  COMMAND ${OMNINDT_PYTHON} ${_generator} --out ${_gen_dir} ${OMNINDT_PARAM_YAML}
  DEPENDS ${_generator} ${OMNINDT_PARAM_YAML}
  COMMENT "Generating the parameter table"
  VERBATIM)
add_library(omnindt_param_table STATIC ${_gen_dir}/param_table.cpp)
target_include_directories(omnindt_param_table PUBLIC ${_gen_dir})
target_link_libraries(omnindt_param_table PRIVATE omnindt_warnings)

add_test(NAME param_generator
  COMMAND ${OMNINDT_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/test -p "*_test.py"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
