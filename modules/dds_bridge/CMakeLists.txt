omnindt_add_module(dds_bridge SOURCES DdsBridge.cpp DEPENDS omnindt_dds omnindt_ulog)

# Functional tests: the bridge on the real bus in lockstep, companions as DDS peers in the same
# process (in its own network namespace: test/support/dds_netns.sh).
omnindt_add_gtest(dds_bridge_test
  SOURCES DdsBridge_test.cpp
  LIBS module_dds_bridge
  LABELS dds)
omnindt_dds_netns(dds_bridge_test)
