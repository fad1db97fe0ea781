omnindt_add_library(omnindt_estimator SOURCES Ekf.cpp WindEstimator.cpp DEPENDS Eigen3::Eigen)

omnindt_add_gtest(estimator_test SOURCES Ekf_test.cpp LIBS omnindt_estimator LABELS estimator)
omnindt_add_gtest(wind_estimator_test SOURCES WindEstimator_test.cpp LIBS omnindt_estimator LABELS estimator)

omnindt_add_benchmark(estimator_bench SOURCES Ekf_bench.cpp LIBS omnindt_estimator)
target_include_directories(estimator_bench PRIVATE ${PROJECT_SOURCE_DIR}/test)
