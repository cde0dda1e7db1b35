rimud_add_benchmark(transport_bench
  SOURCES transport_bench.cpp
  LIBS rimu_transport_codec rimu_candump)
