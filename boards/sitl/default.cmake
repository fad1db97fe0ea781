# The SITL image: every module that flies the simulated vehicle. Order is irrelevant here;
# ROMFS/init.d/rcS decides what starts and when.
set(OMNINDT_BOARD_NAME sitl)
set(OMNINDT_BOARD_DEFAULT_AIRFRAME 4100)
set(OMNINDT_BOARD_LOCKSTEP true)
set(OMNINDT_BOARD_MODULES
  load_mon
  simulator
  logger
  tilt_allocator
  estimator
  wind_estimator
  omni_control
  commander
  flight_mode_manager
  rc_sim
  arm_sim
  ft_sensor
  arm_controller
  battery_balancer
  gauge_sim
  echometer
  ndt_mission
  dds_bridge
)
