# Black-box: the public API of fdi/ only (geometry, parity matrix, EPSA, thresholds, parity
# coverage, the health engine, its bias tracking and the sequential detector).
rimud_add_gtest(fdi_test
  SOURCES geometry_test.cpp parity_matrix_test.cpp epsa_test.cpp threshold_statistics_test.cpp
          parity_coverage_test.cpp health_engine_test.cpp bias_tracking_test.cpp sequential_detector_test.cpp
          health_semantics_test.cpp
          alignment_uncertainty_test.cpp
  LIBS rimu_fdi rimu_health)
# White-box: the group tables and their cache.
rimud_add_gtest(fdi_whitebox_test SOURCES parity_group_table_test.cpp LIBS rimu_fdi)
# Counts allocations with a replaced global operator new (tests/allocation_counter.cpp): its own
# executable.
rimud_add_gtest(fdi_allocations_test SOURCES fdi_allocations_test.cpp ../allocation_counter.cpp LIBS rimu_health NO_PCH)
