rimud_add_benchmark(mc_bench SOURCES mc_bench.cpp LIBS rimu_mc)
