# The README's "How to ..." sections, done as written (Tools/howto/check_howto.py) in a scratch
# copy of the tree with this build's binaries. "How to add a module" compiles a new module, so
# it runs as its own CI step (make check-howto) rather than in every ctest.
foreach(_howto "airframe:How to add an airframe" "scenario:How to add a scenario test")
  string(REPLACE ":" ";" _parts "${_howto}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _title)
  add_test(NAME howto.${_name}
    COMMAND ${OMNINDT_PYTHON} ${PROJECT_SOURCE_DIR}/Tools/howto/check_howto.py "${_title}"
            --root ${PROJECT_SOURCE_DIR} --binaries ${PROJECT_BINARY_DIR})
  omnindt_test_timeout(howto.${_name} 300)
endforeach()
add_test(NAME howto.checker_unit
  COMMAND ${OMNINDT_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/Tools/howto -p "*_test.py")
# The DDS one boots the image in real time with a companion: in its own network namespace, alone.
add_test(NAME howto.dds
  COMMAND ${PROJECT_SOURCE_DIR}/test/support/dds_netns.sh ${OMNINDT_PYTHON} ${PROJECT_SOURCE_DIR}/Tools/howto/check_howto.py
          "How to export a topic over DDS" --root ${PROJECT_SOURCE_DIR} --binaries ${PROJECT_BINARY_DIR})
set_tests_properties(howto.dds PROPERTIES RUN_SERIAL TRUE LABELS "dds")
omnindt_test_timeout(howto.dds 300)
# The DDS how-to reads the topic with build/bin/dds_echo: building omnindt_tests builds it.
if(TARGET dds_echo)
  add_dependencies(omnindt_tests dds_echo)
endif()
