# The autonomous inspection sortie: the inspection plan (YAML), the structure's primitives, the
# corrosion arithmetic, the report (JSON + HTML), the path with clearance and the sortie's state
# machine. Pure: no bus, no clock. Plus the omnindt-sortie-report tool (source in Tools/sortie_report).
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(ZLIB REQUIRED)  # the CRC-32 of an uploaded plan (PlanAssembler)
omnindt_add_library(omnindt_sortie
  SOURCES Structure.cpp Corrosion.cpp InspectionPlan.cpp SortieReport.cpp PathPlanner.cpp Route.cpp Sortie.cpp
          PlanAssembler.cpp
  DEPENDS Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json omnindt_inspection ZLIB::ZLIB)

add_executable(omnindt-sortie-report ${PROJECT_SOURCE_DIR}/Tools/sortie_report/sortie_report.cpp)
target_link_libraries(omnindt-sortie-report PRIVATE omnindt_sortie omnindt_warnings)
set_target_properties(omnindt-sortie-report PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

omnindt_add_gtest(sortie_test
  SOURCES Corrosion_test.cpp InspectionPlan_test.cpp SortieReport_test.cpp Structure_test.cpp PathPlanner_test.cpp Sortie_test.cpp
          PlanAssembler_test.cpp
  LIBS omnindt_sortie
  LABELS sortie)
target_compile_definitions(sortie_test PRIVATE OMNINDT_ROMFS="${PROJECT_SOURCE_DIR}/ROMFS"
  OMNINDT_SORTIE_REPORT_TOOL="$<TARGET_FILE:omnindt-sortie-report>")
add_dependencies(sortie_test omnindt-sortie-report)
omnindt_uses_std_regex(SortieReport_test.cpp)
