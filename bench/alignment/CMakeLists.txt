rimud_add_benchmark(alignment_bench
  SOURCES alignment_bench.cpp
  LIBS rimu_alignment rimu_transport_codec)
