# Black-box: the public API of fdi/ only (geometry, parity matrix, EPSA, thresholds, the health
# engine and its bias tracking).
rimud_add_gtest(fdi_test
  SOURCES geometry_test.cpp parity_matrix_test.cpp epsa_test.cpp threshold_statistics_test.cpp
          health_engine_test.cpp bias_tracking_test.cpp
  LIBS rimu_fdi rimu_health)
# White-box: the group tables and their cache.
rimud_add_gtest(fdi_whitebox_test SOURCES parity_group_table_test.cpp LIBS rimu_fdi)
