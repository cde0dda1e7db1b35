rimud_add_benchmark(daemon_bench
  SOURCES daemon_bench.cpp
  LIBS rimu_daemon_app rimu_daemon_pipeline rimu_candump)
target_compile_definitions(daemon_bench PRIVATE
  RIMUD_SAMPLE_LOG="${PROJECT_SOURCE_DIR}/daemon/samples/sample.log")
