add_library(rimu_alignment_sim STATIC simulated_nodes.cpp)
target_link_libraries(rimu_alignment_sim PUBLIC rimu_driver_types PRIVATE rimud_warnings)

rimud_add_gtest(test_node_clock SOURCES test_node_clock.cpp LIBS rimu_alignment rimu_alignment_sim)
rimud_add_gtest(test_lower_envelope_fit SOURCES test_lower_envelope_fit.cpp LIBS rimu_alignment)
rimud_add_gtest(test_node_sequencer SOURCES test_node_sequencer.cpp LIBS rimu_alignment)
rimud_add_gtest(test_epoch_aligner SOURCES test_epoch_aligner.cpp LIBS rimu_alignment rimu_alignment_sim)

# rimu-align, the binary as a shell runs it and its library in process.
rimud_add_gtest(test_rimu_align SOURCES test_rimu_align.cpp
  LIBS rimu_align_replay rimu_alignment_sim rimu_candump rimu_transport_codec)
add_dependencies(test_rimu_align rimu-align)
target_compile_definitions(test_rimu_align PRIVATE RIMU_ALIGN_BINARY="$<TARGET_FILE:rimu-align>")

rimud_add_gtest(test_alignment_allocations SOURCES test_alignment_allocations.cpp
  LIBS rimu_alignment rimu_alignment_sim)
