# The image in script mode, as a user runs it: boot, rcS, commands, clean shutdown.
set(_img $<TARGET_FILE:omnindt>)
set(_wd ${CMAKE_CURRENT_BINARY_DIR})

add_test(NAME image.boot_and_inspect
  COMMAND ${_img} -d ${_wd}/boot -c "sleep 2; uorb top; param show LM_*; listener cpuload; ps")
set_tests_properties(image.boot_and_inspect PROPERTIES
  PASS_REGULAR_EXPRESSION "rcS: boot complete.*cpuload +0 .*LM_INTERVAL +\\[float\\] 0.5.*TOPIC: cpuload instance 0.*sim_speed: .*load_mon")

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

# Inputs that would wrap, overflow or end the job silently are refused: the job fails and the
# output says why (issue 13).
function(omnindt_image_refuses name args expect)
  add_test(NAME image.refuses_${name}
    COMMAND ${CMAKE_COMMAND} -DIMG=${_img} -DWORKDIR=${_wd}/refuse_${name} "-DARGS=${args}" "-DEXPECT=${expect}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake)
endfunction()
# A failing job must fail for its own reason, said on the console: a crash or a sanitizer report
# also exits non-zero, so WILL_FAIL alone would pass it.
omnindt_image_refuses(unknown_command "-c|no_such_command" "no_such_command: command not found")
omnindt_image_refuses(bad_param_value "-c|param set LM_INTERVAL 1000" "LM_INTERVAL: 1000 is outside \\[0.05, 10\\] s")
omnindt_image_refuses(bad_option "--frobnicate" "omnindt: unknown option '--frobnicate'")
omnindt_image_refuses(airframe_id_that_wraps "-a|4294971396|-c|echo booted" "-a: '4294971396' is not an integer in \\[0, 9999999\\]")
omnindt_image_refuses(speed_that_overflows "--speed|1e300|-c|echo booted" "--speed: '1e300' is not a number in")
omnindt_image_refuses(missing_romfs "-r|/nonexistent|-c|echo booted" "ROMFS root '/nonexistent' is not a directory")
omnindt_image_refuses(missing_airframe "-a|4101|-c|echo booted" "no airframe 4101")
omnindt_image_refuses(rotor_that_wraps "-c|simulator fail 4294967296" "'4294967296' is not an integer in \\[0, 7\\]")
omnindt_image_refuses(push_forever "-c|simulator push 0 0 0 1e300" "'1e300' is not a number in \\[0, 1e\\+06\\]")
omnindt_image_refuses(push_infinite_force "-c|simulator push 1e300 0 0 1" "'1e300' is not a number in \\[-500, 500\\]")
omnindt_image_refuses(vision_jump_too_far "-c|simulator vision_jump 1e300 0 0" "'1e300' is not a number in \\[-1000, 1000\\]")
omnindt_image_refuses(arm_push_overflow "-c|arm_sim push 0 0 0 1e300" "usage: arm_sim push")
omnindt_image_refuses(arm_push_infinite_force "-c|arm_sim push 1e300 0 0 1" "usage: arm_sim push")
omnindt_image_refuses(endless_script "-c|source /dev/zero" "/dev/zero: larger than 1024 KiB")
omnindt_image_refuses(directory_as_script "-c|source /tmp" "/tmp: is a directory")
omnindt_image_refuses(directory_as_scenario "-c|rc_sim play /tmp" "/tmp: is a directory")

# An airframe (or rcS) that says `shutdown` would end the image before its job ran: refused, the
# boot fails.
add_test(NAME image.refuses_shutdown_in_an_airframe
  COMMAND sh -c "rm -rf ${_wd}/sd_romfs && cp -r ${PROJECT_SOURCE_DIR}/ROMFS ${_wd}/sd_romfs && echo shutdown >> ${_wd}/sd_romfs/init.d/airframes/4100_omnindt_octa && ${CMAKE_COMMAND} -DIMG=${_img} -DWORKDIR=${_wd}/sd_run '-DARGS=-r|${_wd}/sd_romfs|-c|echo the job ran' '-DEXPECT=shutdown: refused: an airframe file cannot end the image' -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.cmake")

# SYS_AUTOCONFIG resets the parameters once: the flag is cleared in the saved file, so the next
# boot keeps what was set after the reset (and SYS_AUTOSTART survives the reset).
add_test(NAME image.autoconfig_resets_once
  COMMAND sh -c "rm -rf ${_wd}/autoconf && ${_img} -d ${_wd}/autoconf -c 'param set SYS_AUTOCONFIG 1; param set LM_INTERVAL 1.5; param save' >/dev/null 2>&1 && ${_img} -d ${_wd}/autoconf -c 'param show LM_INTERVAL; param set LM_INTERVAL 2.5; param save' && ${_img} -d ${_wd}/autoconf -c 'param show LM_INTERVAL; param show SYS_AUTOCONFIG'")
set_tests_properties(image.autoconfig_resets_once PROPERTIES
  PASS_REGULAR_EXPRESSION "SYS_AUTOCONFIG set: parameters reset[^\n]*flag cleared.*  LM_INTERVAL +\\[float\\] 0.5.*\\* LM_INTERVAL +\\[float\\] 2.5.*  SYS_AUTOCONFIG +\\[bool\\] 0"
  FAIL_REGULAR_EXPRESSION "(SYS_AUTOCONFIG set.*){2}")

# A scenario named without a path is the ROMFS's, wherever the image was started from.
add_test(NAME image.scenario_found_in_the_romfs_from_any_directory
  COMMAND sh -c "cd / && ${_img} -d ${_wd}/anydir -c 'rc_sim play takeoff_hold.scenario'")
set_tests_properties(image.scenario_found_in_the_romfs_from_any_directory PROPERTIES
  PASS_REGULAR_EXPRESSION "rc_sim: playing [^\n]*ROMFS/scenarios/takeoff_hold.scenario")

# Fault injection commands (issue 13): each takes ranged values only, and each fault shows in its
# module's status.
omnindt_image_refuses(servo_unit_that_wraps "-c|simulator servo stuck 4294967296" "'4294967296' is not an integer in \\[0, 3\\]")
omnindt_image_refuses(gust_infinite "-c|simulator gust 1e300 0 1" "'1e300' is not a number in \\[-50, 50\\]")
omnindt_image_refuses(gust_forever "-c|simulator gust 5 0 1e300" "'1e300' is not a number in \\[0.1, 1e\\+06\\]")
omnindt_image_refuses(vision_off_forever "-c|simulator vision off 1e300" "'1e300' is not a number in \\[0.01, 1e\\+06\\]")
omnindt_image_refuses(battery_above_full "-c|simulator battery 2" "'2' is not a number in \\[0, 1\\]")
omnindt_image_refuses(ft_bias_infinite "-c|arm_sim ft bias 1e300 0 0" "'1e300' is not a number in \\[-50, 50\\]")
omnindt_image_refuses(ft_unknown_fault "-c|arm_sim ft melted" "usage: arm_sim ft ok\\|stale\\|drop\\|nan\\|saturate")
omnindt_image_refuses(carriage_unknown_fault "-c|arm_sim carriage jammed" "usage: arm_sim carriage stuck\\|free")
add_test(NAME image.fault_commands_show_in_status
  COMMAND ${_img} -d ${_wd}/faults -c "simulator servo stuck 1; simulator vision off; simulator gust 3 0 2; sleep 1; simulator status; arm_sim carriage stuck; arm_sim ft saturate; arm_sim status")
set_tests_properties(image.fault_commands_show_in_status PROPERTIES
  PASS_REGULAR_EXPRESSION "stuck servos 0x2, vision lost.*carriage -?[0-9.]+ m \\(STUCK\\), F/T fault saturated")
# A job injects faults at set times (ROMFS/sitl/fault_job, `make sitl MISSION=faults`).
add_test(NAME image.fault_job_flies_on_and_aborts_the_cycle
  COMMAND ${_img} -d ${_wd}/fault_job -s ${PROJECT_SOURCE_DIR}/ROMFS/sitl/fault_job)
set_tests_properties(image.fault_job_flies_on_and_aborts_the_cycle PROPERTIES
  PASS_REGULAR_EXPRESSION "cycles ok 0 failed 1, last reason ft_stale\n  report [^\n]*: open, 1 records written.*commander: disarmed, nav hold \\(pilot: hold\\), landed\n.*> rotor failure: mask 0x04")
