# The publish/subscribe bus: generated topic table + Publication / Subscription.
omnindt_add_library(omnindt_uorb
  SOURCES DeviceNode.cpp Subscription.cpp TypeCheck.cpp SubscriptionCallback.cpp message_format.cpp uorb_commands.cpp
  DEPENDS omnindt_msgs omnindt_platform)

omnindt_add_gtest(uorb_test
  SOURCES uorb_test.cpp TypeCheck_test.cpp
  LIBS omnindt_uorb)
