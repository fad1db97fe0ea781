# The build's own contract: OMNINDT_SKIP takes folder paths, and leaving a folder out either
# configures or names what still needs it. Each test configures the tree into its own folder.
set(_src ${PROJECT_SOURCE_DIR})
set(_runs ${PROJECT_BINARY_DIR}/test-runs/configure)

function(omnindt_configure_test name skip regex)
  add_test(NAME configure.${name}
    COMMAND ${CMAKE_COMMAND} -E env --unset=OMNINDT_SKIP
            ${CMAKE_COMMAND} -S ${_src} -B ${_runs}/${name} -DOMNINDT_SKIP=${skip}
            -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE})
  set_tests_properties(configure.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${regex}" TIMEOUT 120
                       RUN_SERIAL TRUE)
endfunction()

# lib/simulation and modules/simulation share a leaf name: a bare name is refused, not guessed.
omnindt_configure_test(skip_bare_name_is_refused simulation
  "OMNINDT_SKIP: 'simulation' is not a folder path; write lib/simulation or modules/simulation")
omnindt_configure_test(skip_unknown_folder_is_refused modules/no_such_module
  "OMNINDT_SKIP: 'modules/no_such_module' names no folder")
# A library others need: every dependant is named at configure time, not a link error later.
omnindt_configure_test(skip_needed_library_names_its_dependants lib/simulation
  "modules/arm_sim \\(module_arm_sim\\) needs omnindt_simulation.*modules/simulation \\(module_simulator\\) needs omnindt_simulation")
# The arm controller is one module among others: without it the image still configures (the
# shared arm description lives in lib/armmod).
omnindt_configure_test(skip_arm_controller_configures modules/arm_controller
  "board sitl: module 'arm_controller' left out.*Generating done")
