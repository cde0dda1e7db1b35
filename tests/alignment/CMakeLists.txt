add_library(rimu_alignment_sim STATIC simulated_nodes.cpp)
target_link_libraries(rimu_alignment_sim PUBLIC rimu_driver_types PRIVATE rimud_warnings)

# The clock model, the envelope fit, the sequencer, the aligner; rimu-align, the binary as a
# shell runs it and its library in process.
rimud_add_gtest(alignment_test
  SOURCES node_clock_test.cpp lower_envelope_fit_test.cpp node_sequencer_test.cpp epoch_aligner_test.cpp
          rimu_align_test.cpp
  LIBS rimu_alignment rimu_alignment_sim rimu_align rimu_candump rimu_transport_codec)
add_dependencies(alignment_test rimu-align)
target_compile_definitions(alignment_test PRIVATE RIMU_ALIGN_BINARY="$<TARGET_FILE:rimu-align>")

# Counts allocations with a replaced global operator new (tests/allocation_counter.cpp): an
# executable of its own, so it counts only its own tests.
rimud_add_gtest(alignment_allocations_test SOURCES alignment_allocations_test.cpp ../allocation_counter.cpp
  LIBS rimu_alignment rimu_alignment_sim NO_PCH)
