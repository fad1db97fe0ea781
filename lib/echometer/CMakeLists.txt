# Thickness-gauge serial protocols (Cygnus), the serial port and the pseudo-terminal that plays a
# gauge in SITL. No bus: the echometer and gauge_sim modules wire it.
omnindt_add_library(omnindt_echometer
  SOURCES CygnusProtocol.cpp SerialPort.cpp PseudoTerminal.cpp
  DEPENDS omnindt_util)

omnindt_add_gtest(echometer_test
  SOURCES CygnusProtocol_test.cpp SerialIo_test.cpp
  LIBS omnindt_echometer
  LABELS echometer)

omnindt_add_benchmark(echometer_bench SOURCES Protocol_bench.cpp LIBS omnindt_echometer)
