add_library(rimu_fdi
  geometry.cpp
  noise_model.cpp
  thresholds.cpp
  parity_matrix.cpp
  parity_group_table.cpp
  parity_coverage.cpp
  extended_parity_space.cpp)
target_include_directories(rimu_fdi PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_fdi PUBLIC Eigen3::Eigen Boost::headers PRIVATE rimud_warnings)

# The online health engine: per-epoch FDI turned into latched per-sensor health.
add_library(rimu_health
  health/health_status.cpp
  health/sequential_detector.cpp
  health/residual_bias_tracker.cpp
  health/health_engine.cpp)
target_include_directories(rimu_health PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_health PUBLIC rimu_fdi PRIVATE rimud_warnings)
