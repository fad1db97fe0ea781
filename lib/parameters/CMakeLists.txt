# Run-time parameter store, typed handles and the `param` command.
omnindt_add_library(omnindt_parameters
  SOURCES param.cpp param_command.cpp
  DEPENDS omnindt_param_table omnindt_uorb omnindt_util)

omnindt_add_gtest(parameters_test
  SOURCES param_test.cpp
  LIBS omnindt_parameters)
