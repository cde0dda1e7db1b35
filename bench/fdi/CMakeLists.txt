rimud_add_benchmark(fdi_bench SOURCES epsa_bench.cpp LIBS rimu_fdi)
