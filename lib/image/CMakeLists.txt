# Boot sequence and shell loop shared by every board's executable.
omnindt_add_library(omnindt_image SOURCES image.cpp DEPENDS omnindt_parameters omnindt_uorb omnindt_platform)
target_compile_definitions(omnindt_image PRIVATE
  OMNINDT_DEFAULT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS" OMNINDT_VERSION="${PROJECT_VERSION}")
