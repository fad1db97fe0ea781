omnindt_add_module(rc_sim SOURCES RcScenario.cpp RcSim.cpp)
omnindt_add_gtest(rc_sim_test SOURCES RcScenario_test.cpp LIBS module_rc_sim)
