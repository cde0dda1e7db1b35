# Timestamp alignment: raw node samples in, epochs on a common host-time grid out. Pure (no I/O,
# no clock reads), so it is tested and replayed exactly.
add_library(rimu_alignment STATIC
  aligner_config.cpp
  epoch_aligner.cpp
  interpolation.cpp
  lower_envelope_fit.cpp
  node_clock.cpp
  node_sequencer.cpp)
target_link_libraries(rimu_alignment PUBLIC rimu_driver_types PRIVATE rimud_warnings)
