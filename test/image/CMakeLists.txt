# The image in script mode, as a user runs it: boot, rcS, commands, clean shutdown.
set(_img $<TARGET_FILE:omnindt>)
set(_wd ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME image.boot_and_inspect
  COMMAND ${_img} -d ${_wd}/boot -c "sleep 2; uorb top; param show LM_*; listener cpuload; ps")
set_tests_properties(image.boot_and_inspect PROPERTIES
  PASS_REGULAR_EXPRESSION "rcS: boot complete.*cpuload +0 .*LM_INTERVAL +\\[float\\] 0.5.*TOPIC: cpuload instance 0.*sim_speed: .*load_mon")

add_test(NAME image.unknown_command_fails
  COMMAND ${_img} -d ${_wd}/unknown -c "no_such_command")
set_tests_properties(image.unknown_command_fails PROPERTIES WILL_FAIL TRUE)

add_test(NAME image.bad_param_value_fails
  COMMAND ${_img} -d ${_wd}/badparam -c "param set LM_INTERVAL 1000")
set_tests_properties(image.bad_param_value_fails PROPERTIES WILL_FAIL TRUE)

add_test(NAME image.bad_option_fails COMMAND ${_img} --frobnicate)
set_tests_properties(image.bad_option_fails PROPERTIES WILL_FAIL TRUE)

# Parameters survive a reboot through the saved file.
add_test(NAME image.param_save_then_boot
  COMMAND sh -c "rm -rf ${_wd}/persist && ${_img} -d ${_wd}/persist -c 'param set LM_INTERVAL 1.5; param save' && ${_img} -d ${_wd}/persist -c 'param show LM_INTERVAL'")
set_tests_properties(image.param_save_then_boot PROPERTIES PASS_REGULAR_EXPRESSION "\\* LM_INTERVAL +\\[float\\] 1.5")

# A corrupt parameter file is reported; the image boots with defaults.
add_test(NAME image.corrupt_param_file_boots_with_defaults
  COMMAND sh -c "mkdir -p ${_wd}/corrupt && printf 'garbage\\n' > ${_wd}/corrupt/parameters.txt && ${_img} -d ${_wd}/corrupt -c 'param show LM_INTERVAL'")
set_tests_properties(image.corrupt_param_file_boots_with_defaults PROPERTIES
  PASS_REGULAR_EXPRESSION "booting with defaults.*  LM_INTERVAL +\\[float\\] 0.5")

# Same script twice in lockstep: identical output apart from wall-clock figures (cpuload).
add_test(NAME image.lockstep_runs_are_identical
  COMMAND sh -c "for i in 1 2; do ${_img} -d ${_wd}/det$i -c 'sleep 3; uorb top; work_queue status' | grep -v -e 'us avg' > ${_wd}/det$i.txt; done; cmp ${_wd}/det1.txt ${_wd}/det2.txt")

# rcS starts the simulated gauge before its driver: the driver opens the pty at boot and reads the
# gauge's no-reading packets (nothing touches the probe) at 4 Hz.
add_test(NAME image.sitl_gauge_reaches_the_driver
  COMMAND ${_img} -d ${_wd}/gauge -c "sleep 3; echometer status")
set_tests_properties(image.sitl_gauge_reaches_the_driver PROPERTIES
  PASS_REGULAR_EXPRESSION "gauge_pty \\(cygnus, 2400 baud\\): open\npackets 12: 0 readings, 12 no-readings; errors 0")
