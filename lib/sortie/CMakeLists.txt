# The autonomous inspection sortie: the inspection plan (YAML), the structure's primitives, the
# corrosion arithmetic, the report (JSON + HTML), the path with clearance and the sortie's state
# machine. Pure: no bus, no clock.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
omnindt_add_library(omnindt_sortie
  SOURCES Structure.cpp Corrosion.cpp InspectionPlan.cpp
  DEPENDS Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json omnindt_inspection)

omnindt_add_gtest(sortie_test
  SOURCES Corrosion_test.cpp InspectionPlan_test.cpp
  LIBS omnindt_sortie
  LABELS sortie)
target_compile_definitions(sortie_test PRIVATE OMNINDT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS")
