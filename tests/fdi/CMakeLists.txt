# Black-box: the public API of fdi/ only.
rimud_add_gtest(fdi_geometry_test SOURCES geometry_test.cpp LIBS rimu_fdi)
rimud_add_gtest(fdi_parity_matrix_test SOURCES parity_matrix_test.cpp LIBS rimu_fdi)
rimud_add_gtest(fdi_epsa_test SOURCES epsa_test.cpp LIBS rimu_fdi)
rimud_add_gtest(fdi_threshold_statistics_test SOURCES threshold_statistics_test.cpp LIBS rimu_fdi)
rimud_add_gtest(fdi_parity_coverage_test SOURCES parity_coverage_test.cpp LIBS rimu_fdi)
# White-box: the group tables and their cache.
rimud_add_gtest(fdi_parity_group_table_test SOURCES parity_group_table_test.cpp LIBS rimu_fdi)
rimud_add_gtest(fdi_health_engine_test SOURCES health_engine_test.cpp LIBS rimu_health)
rimud_add_gtest(fdi_bias_tracking_test SOURCES bias_tracking_test.cpp LIBS rimu_health)
rimud_add_gtest(fdi_sequential_detector_test SOURCES sequential_detector_test.cpp LIBS rimu_health)
# Counts allocations with a replaced global operator new: its own executable.
rimud_add_gtest(fdi_allocations_test SOURCES fdi_allocations_test.cpp LIBS rimu_health)
