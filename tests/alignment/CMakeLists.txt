add_library(rimu_alignment_sim STATIC simulated_nodes.cpp)
target_link_libraries(rimu_alignment_sim PUBLIC rimu_driver_types PRIVATE rimud_warnings)

rimud_add_gtest(alignment_node_clock_test SOURCES node_clock_test.cpp LIBS rimu_alignment rimu_alignment_sim)
rimud_add_gtest(alignment_lower_envelope_fit_test SOURCES lower_envelope_fit_test.cpp LIBS rimu_alignment)
rimud_add_gtest(alignment_node_sequencer_test SOURCES node_sequencer_test.cpp LIBS rimu_alignment)
rimud_add_gtest(alignment_epoch_aligner_test SOURCES epoch_aligner_test.cpp LIBS rimu_alignment rimu_alignment_sim)

# rimu-align, the binary as a shell runs it and its library in process.
rimud_add_gtest(alignment_rimu_align_test SOURCES rimu_align_test.cpp
  LIBS rimu_align rimu_alignment_sim rimu_candump rimu_transport_codec)
add_dependencies(alignment_rimu_align_test rimu-align)
target_compile_definitions(alignment_rimu_align_test PRIVATE RIMU_ALIGN_BINARY="$<TARGET_FILE:rimu-align>")

rimud_add_gtest(alignment_allocations_test SOURCES alignment_allocations_test.cpp
  LIBS rimu_alignment rimu_alignment_sim)
