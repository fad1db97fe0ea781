# Boots the SITL image with the logger from rcS, lets 3 s of virtual time pass, then checks
# the file it wrote with omnindt-ulog (and the plot tool, which must cope with a bare log).
file(REMOVE_RECURSE ${WORKDIR})
execute_process(COMMAND ${OMNINDT} -d ${WORKDIR} -c "sleep 3; logger status"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "omnindt failed (${rc})")
endif()
if(NOT out MATCHES "file [^\n]*log001\\.ulg")
  message(FATAL_ERROR "logger status does not name a log file")
endif()
file(GLOB_RECURSE logs ${WORKDIR}/log/*.ulg)
list(LENGTH logs n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "expected one log file, found ${n}: ${logs}")
endif()
execute_process(COMMAND ${ULOG} info ${logs} RESULT_VARIABLE rc OUTPUT_VARIABLE info)
message("${info}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "omnindt-ulog info failed")
endif()
foreach(want "sys_name \\(char\\[7\\]\\): omnindt" "airframe \\(char\\[[0-9]+\\]\\): 4100_" "dropouts: 0 " "logger: writing")
  if(NOT info MATCHES "${want}")
    message(FATAL_ERROR "omnindt-ulog info lacks '${want}'")
  endif()
endforeach()
if(info MATCHES "truncated|warning")
  message(FATAL_ERROR "the log of a clean shutdown must be complete")
endif()
execute_process(COMMAND ${ULOG} topics ${logs} RESULT_VARIABLE rc OUTPUT_VARIABLE topics)
message("${topics}")
if(NOT topics MATCHES "cpuload")
  message(FATAL_ERROR "cpuload is not in the log")
endif()
execute_process(COMMAND ${ULOG} csv ${logs} cpuload RESULT_VARIABLE rc OUTPUT_VARIABLE csv)
if(NOT rc EQUAL 0 OR NOT csv MATCHES "^timestamp,load,ram_usage,sim_speed\n")
  message(FATAL_ERROR "csv of cpuload: ${csv}")
endif()
execute_process(COMMAND ${PYTHON} ${PLOT} ${logs} -o ${WORKDIR}/plots RESULT_VARIABLE rc OUTPUT_VARIABLE plot ERROR_VARIABLE plot_err)
message("${plot}${plot_err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "plot_flight failed on a log with only system topics")
endif()

# `logger off` closes the file, `logger on` starts the next one in the same session, `logger
# stop` closes cleanly: two complete files.
file(REMOVE_RECURSE ${WORKDIR}2)
execute_process(COMMAND ${OMNINDT} -d ${WORKDIR}2 -c "sleep 1; logger off; logger status; logger on; sleep 1; logger stop"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0 OR NOT out MATCHES "not logging")
  message(FATAL_ERROR "logger off/on/stop failed (${rc})")
endif()
foreach(f log001 log002)
  set(path ${WORKDIR}2/log/sess001/${f}.ulg)
  execute_process(COMMAND ${ULOG} info ${path} RESULT_VARIABLE rc OUTPUT_VARIABLE info)
  if(NOT rc EQUAL 0 OR info MATCHES "truncated|warning" OR NOT info MATCHES "cpuload|subscriptions: [1-9]")
    message(FATAL_ERROR "${path}: ${info}")
  endif()
endforeach()

# `omnindt-ulog csv <file>` without a topic writes one CSV per topic instance next to the log.
execute_process(COMMAND ${ULOG} csv ${WORKDIR}2/log/sess001/log001.ulg RESULT_VARIABLE rc OUTPUT_VARIABLE listed)
if(NOT rc EQUAL 0 OR NOT EXISTS ${WORKDIR}2/log/sess001/log001_cpuload_0.csv)
  message(FATAL_ERROR "csv of every topic: ${listed}")
endif()

# A killed image (real time, killed by the timeout) leaves a log that reads up to its last
# complete message.
file(REMOVE_RECURSE ${WORKDIR}3)
execute_process(COMMAND ${OMNINDT} -d ${WORKDIR}3 --realtime -c "sleep 60" TIMEOUT 3
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
message("killed image: ${rc}")
if(rc EQUAL 0)
  message(FATAL_ERROR "the image should have been killed by the timeout")
endif()
execute_process(COMMAND ${ULOG} info ${WORKDIR}3/log/sess001/log001.ulg RESULT_VARIABLE rc OUTPUT_VARIABLE info)
message("${info}")
if(NOT rc EQUAL 0 OR NOT info MATCHES "sys_name" OR NOT info MATCHES "cpuload|subscriptions: [1-9]")
  message(FATAL_ERROR "log of the killed image unreadable")
endif()
string(REGEX REPLACE "warning: truncated[^\n]*\n" "" rest "${info}")
if(rest MATCHES "warning")
  message(FATAL_ERROR "log of the killed image has more than a cut tail")
endif()

# LOG_MODE 1: one file per flight, from arming to disarming (needs the commander module).
file(REMOVE_RECURSE ${WORKDIR}4)
execute_process(COMMAND ${OMNINDT} -d ${WORKDIR}4 -c "help"
                OUTPUT_VARIABLE help ERROR_QUIET)
if(help MATCHES "\n  commander ")
  execute_process(COMMAND ${OMNINDT} -d ${WORKDIR}4 -c
                  "param set LOG_MODE 1; logger stop; logger start; sleep 2; commander arm; sleep 2; commander disarm; sleep 2; commander arm; sleep 1; commander disarm -f; sleep 1"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  file(GLOB flights ${WORKDIR}4/log/sess001/*.ulg)
  list(LENGTH flights n)
  if(NOT rc EQUAL 0 OR NOT n EQUAL 2)
    message(FATAL_ERROR "LOG_MODE 1: expected 2 flight files, found ${n} (rc ${rc})\n${out}${err}")
  endif()
  execute_process(COMMAND ${ULOG} csv ${WORKDIR}4/log/sess001/log001.ulg vehicle_status OUTPUT_VARIABLE st)
  # arming_state of the file's first vehicle_status sample must be ARMED (2).
  string(REPLACE "\n" ";" rows "${st}")
  list(GET rows 0 header)
  list(GET rows 1 first)
  string(REPLACE "," ";" header "${header}")
  string(REPLACE "," ";" first "${first}")
  list(FIND header arming_state col)
  list(GET first ${col} state)
  if(col LESS 0 OR NOT state EQUAL 2)
    message(FATAL_ERROR "the first flight's log starts with arming_state '${state}', not ARMED")
  endif()
else()
  message("no commander in this image: LOG_MODE 1 not checked")
endif()

# LOG_MAX_MB: a file that reaches the limit goes on in the next one; every file is a whole log
# (its own definitions, no cut tail) of at most the limit plus what was queued meanwhile.
file(REMOVE_RECURSE ${WORKDIR}5)
execute_process(COMMAND ${OMNINDT} -d ${WORKDIR}5 -c "param set LOG_MAX_MB 1; logger off; logger on; sleep 8; logger stop"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(GLOB parts ${WORKDIR}5/log/sess001/*.ulg)
list(LENGTH parts n)
if(NOT rc EQUAL 0 OR n LESS 3 OR NOT "${out}${err}" MATCHES "reached LOG_MAX_MB")
  message(FATAL_ERROR "LOG_MAX_MB 1: expected 3 or more files, found ${n} (rc ${rc})\n${out}${err}")
endif()
foreach(part ${parts})
  file(SIZE ${part} size)
  execute_process(COMMAND ${ULOG} info ${part} RESULT_VARIABLE rc OUTPUT_VARIABLE info)
  if(NOT rc EQUAL 0 OR info MATCHES "truncated|warning" OR NOT info MATCHES "sys_name" OR size GREATER 1179648)
    message(FATAL_ERROR "${part} (${size} B): ${info}")
  endif()
endforeach()

# LOG_MIN_FREE_MB: with less free space than the floor no file is started, and the console
# says why.
file(REMOVE_RECURSE ${WORKDIR}6)
execute_process(COMMAND ${OMNINDT} -d ${WORKDIR}6 -c "param set LOG_MIN_FREE_MB 10000000; logger off; logger on"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(GLOB_RECURSE none ${WORKDIR}6/log/*.ulg)
if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "under the floor of 10000000 MiB: not logging" OR none)
  message(FATAL_ERROR "LOG_MIN_FREE_MB: logger on must fail and leave no file (rc ${rc}, files ${none})\n${out}${err}")
endif()

# The disk refuses writes (the file size limit, which cuts a write like a full disk does): the
# image survives (no SIGXFSZ), the console says so, and the file stays a valid log with the
# lost stretches marked as dropouts.
find_program(PRLIMIT prlimit)
if(PRLIMIT)
  file(REMOVE_RECURSE ${WORKDIR}7)
  execute_process(COMMAND ${PRLIMIT} --fsize=3000000 ${OMNINDT} -d ${WORKDIR}7 -c "sleep 10; logger status"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT "${out}${err}" MATCHES "logger: cannot write [^\n]*File too large" OR NOT out MATCHES "write errors [1-9]")
    message(FATAL_ERROR "file size limit: the image must survive and report it (rc ${rc})\n${out}${err}")
  endif()
  execute_process(COMMAND ${ULOG} info ${WORKDIR}7/log/sess001/log001.ulg RESULT_VARIABLE rc OUTPUT_VARIABLE info)
  if(NOT rc EQUAL 0 OR info MATCHES "truncated|warning" OR NOT info MATCHES "dropouts: [1-9]")
    message(FATAL_ERROR "the log of a refused disk must stay valid and mark its gaps: ${info}")
  endif()
else()
  message("no prlimit: the full-disk case is not checked")
endif()
