# Time (real and lockstep), work queues and executors, perf counters, module base and shell.
omnindt_add_library(omnindt_platform
  SOURCES time.cpp perf_counter.cpp work_queue.cpp shell.cpp module.cpp
  DEPENDS Threads::Threads)

omnindt_add_gtest(platform_test
  SOURCES work_queue_test.cpp shell_test.cpp
  LIBS omnindt_platform)
