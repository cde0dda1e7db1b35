rimud_add_benchmark(fdi_bench SOURCES epsa_bench.cpp LIBS rimu_fdi)
rimud_add_benchmark(health_bench SOURCES health_bench.cpp LIBS rimu_health)
