rimud_add_benchmark(server_bench
  SOURCES health_server_bench.cpp
  LIBS rimu_health_server)
