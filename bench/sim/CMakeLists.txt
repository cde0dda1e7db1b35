rimud_add_benchmark(sim_bench SOURCES sim_bench.cpp LIBS rimu_sim)
