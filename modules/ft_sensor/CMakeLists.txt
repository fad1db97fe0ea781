omnindt_add_module(ft_sensor SOURCES FtSensor.cpp DEPENDS omnindt_armmod omnindt_ulog)
