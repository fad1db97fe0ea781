# A line of text for the flight log (PX4's log_message): published by OMNI_INFO/OMNI_WARN/...
# (lib/ulog/log.hpp) from any module, written by the logger as a ULog 'L' message.
uint64 timestamp	# time since boot (us)
uint8 severity		# syslog level: 0 emergency, 1 alert, 2 critical, 3 error, 4 warning, 5 notice, 6 info, 7 debug
char[127] text		# NUL-terminated unless all 127 characters are used
uint8 ORB_QUEUE_LENGTH = 8
