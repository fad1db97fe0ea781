# Inspection records: the measurement record, its JSON form and the durable JSON Lines report.
find_package(nlohmann_json 3.10 REQUIRED)
omnindt_add_library(omnindt_inspection
  SOURCES MeasurementRecord.cpp ReportWriter.cpp
  DEPENDS nlohmann_json::nlohmann_json)
