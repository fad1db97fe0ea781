# Runs the image with ARGS ('|'-separated) and requires a non-zero exit and output (stdout and
# stderr) matching EXPECT: a refusal must fail the job and say why.
string(REPLACE "|" ";" args "${ARGS}")
if(DEFINED WORKDIR)
  file(REMOVE_RECURSE ${WORKDIR})
  list(PREPEND args -d ${WORKDIR})
endif()
execute_process(COMMAND ${IMG} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
message("${out}${err}")
if(rc EQUAL 0)
  message(FATAL_ERROR "exit 0: the image must fail")
endif()
# A refusal exits with a code; a crash (a signal, e.g. a sanitizer's abort) is not a refusal.
if(NOT rc MATCHES "^[0-9]+$" OR "${out}${err}" MATCHES "ERROR: (Address|Leak)Sanitizer|runtime error:")
  message(FATAL_ERROR "the image crashed (${rc}) instead of refusing")
endif()
if(NOT "${out}${err}" MATCHES "${EXPECT}")
  message(FATAL_ERROR "the output does not say '${EXPECT}' (exit ${rc})")
endif()
