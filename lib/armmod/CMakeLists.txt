# What the arm modules share (home pose parameters, mounting, conversions): header-only.
omnindt_add_library(omnindt_armmod INTERFACE
  DEPENDS omnindt_arm omnindt_vehicle omnindt_parameters omnindt_platform)
