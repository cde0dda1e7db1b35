add_library(rimu_alignment_sim STATIC simulated_nodes.cpp)
target_link_libraries(rimu_alignment_sim PUBLIC rimu_driver_types PRIVATE rimud_warnings)

# The clock model, the envelope fit, the sequencer, the aligner; rimu-align, the binary as a
# shell runs it and its library in process.
rimud_add_gtest(alignment_test
  SOURCES node_clock_test.cpp lower_envelope_fit_test.cpp node_sequencer_test.cpp epoch_aligner_test.cpp
          rimu_align_test.cpp alignment_uncertainty_test.cpp
  LIBS rimu_alignment rimu_alignment_sim rimu_align rimu_candump rimu_transport_codec)
add_dependencies(alignment_test rimu-align)
target_compile_definitions(alignment_test PRIVATE RIMU_ALIGN_BINARY="$<TARGET_FILE:rimu-align>")

# Counts allocations with a replaced global operator new (tests/allocation_counter.cpp): an
# executable of its own, so it counts only its own tests.
rimud_add_gtest(alignment_allocations_test SOURCES alignment_allocations_test.cpp ../allocation_counter.cpp
  LIBS rimu_alignment rimu_alignment_sim NO_PCH)

# The two measurements on the real flights run in the release flavour only (like the real-flight
# scenarios, tests/scenarios): under ASan + UBSan they replay minutes of flight (96 s and 23 s
# of the sanitize ctest in CI) through the aligner code alignment_test covers there already.
if(RIMUD_SANITIZE)
  return()
endif()

# Linear against cubic interpolation on the real flights of shared/real-data/imu (CI has
# shared/ beside the clone); prints docs/alignment.md's "Interpolants" table.
set(RIMU_REAL_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/real-data" CACHE PATH
    "the real-data folder of shared/ (candump/ logs the replay tests read)")
rimud_add_gtest(alignment_interpolant_test SOURCES interpolant_measurement_test.cpp LIBS rimu_alignment)
target_compile_definitions(alignment_interpolant_test PRIVATE RIMU_REAL_DATA_DIR="${RIMU_REAL_DATA_DIR}")

# The aligner's uncertainty against the truth on the healthy real-flight scenarios
# (tests/scenarios/flights/, rimu-sim in process): prints docs/alignment.md's "On the real
# flights" table (the test's header says what it asserts).
rimud_add_gtest(alignment_flight_whitening_test SOURCES flight_whitening_test.cpp LIBS rimu_alignment rimu_sim)
target_compile_definitions(alignment_flight_whitening_test PRIVATE RIMU_REAL_DATA_DIR="${RIMU_REAL_DATA_DIR}"
  RIMU_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/tests/scenarios")

# How arrivals spread above their envelope on the real buses of shared/real-data/candump:
# prints docs/alignment.md's "On a real bus" table.
rimud_add_gtest(alignment_real_bus_test SOURCES real_bus_arrivals_test.cpp LIBS rimu_alignment rimu_candump)
target_compile_definitions(alignment_real_bus_test PRIVATE RIMU_REAL_DATA_DIR="${RIMU_REAL_DATA_DIR}")
