# Inspection records: the measurement record, its JSON form and the durable JSON Lines report.
find_package(nlohmann_json 3.10 REQUIRED)
omnindt_add_library(omnindt_inspection
  SOURCES MeasurementRecord.cpp ReportWriter.cpp
  DEPENDS nlohmann_json::nlohmann_json omnindt_util)

omnindt_add_gtest(inspection_test
  SOURCES ReportWriter_test.cpp
  LIBS omnindt_inspection
  LABELS inspection)
target_compile_definitions(inspection_test PRIVATE
  OMNINDT_REPORT_SAMPLE="${PROJECT_SOURCE_DIR}/Tools/ndt_report/test_data/sample_report.jsonl")

# Tools/ndt_report (JSON lines -> CSV and a summary table), Python standard library only.
add_test(NAME ndt_report_tool
  COMMAND ${OMNINDT_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/Tools/ndt_report -p "*_test.py"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
