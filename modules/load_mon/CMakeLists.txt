omnindt_add_module(load_mon SOURCES LoadMon.cpp)
