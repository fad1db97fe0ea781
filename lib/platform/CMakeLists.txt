# Time (real and lockstep), work queues and executors, perf counters, module base and shell.
omnindt_add_library(omnindt_platform
  SOURCES time.cpp perf_counter.cpp work_queue.cpp shell.cpp module.cpp romfs.cpp
  DEPENDS omnindt_util Threads::Threads)
target_compile_definitions(omnindt_platform PRIVATE OMNINDT_DEFAULT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS")

omnindt_add_gtest(platform_test
  SOURCES work_queue_test.cpp shell_test.cpp
  LIBS omnindt_platform)
