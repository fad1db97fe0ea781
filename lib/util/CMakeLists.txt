# Header-only pieces every library may use: the error style (Expected, Status).
omnindt_add_library(omnindt_util INTERFACE)
