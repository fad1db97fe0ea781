# Digital filters of the control path (low-pass, notch): header-only.
omnindt_add_library(omnindt_filters INTERFACE DEPENDS Eigen3::Eigen)
omnindt_add_gtest(filters_test SOURCES Biquad_test.cpp LIBS omnindt_filters)
