# Fuzz targets (libFuzzer) for every input rimud reads: candump lines, the slcan byte stream,
# CAN frames, health-socket requests, the TOML configuration, and whole frame sequences
# through the pipeline. docs/robustness.md has the figures and the command lines.
#
# RIMUD_FUZZ=ON (clang only; scripts/build.sh fuzz): each target is a libFuzzer binary, and
# every target of the tree is built with coverage instrumentation and ASan/UBSan; CTest runs
# each fuzzer for a bounded time over its corpus (label `fuzz`) and runs the committed inputs
# once (label `fuzz-replay`). Build only `fuzz_targets` in that tree (CI does).
# RIMUD_FUZZ=OFF (any compiler): each target is linked with replay_main.cpp instead and
# CTest replays the committed corpus once (label `fuzz-replay`), so the seeds and every
# regression input found so far run in the release build too.
option(RIMUD_FUZZ "Build the libFuzzer targets (needs clang) and run them under CTest" OFF)
set(RIMUD_FUZZ_SECONDS 20 CACHE STRING "How long CTest runs each fuzz target, in seconds")
# Not in the sanitizer flavour (RIMUD_SANITIZE): CI's fuzz flavour replays the same committed
# inputs under ASan + UBSan (label fuzz-replay) beside its timed runs, so here they only cost
# the sanitizer build ~39 unit-seconds (docs/performance.md, "CI time"). Release replays them.
if(RIMUD_SANITIZE AND NOT RIMUD_FUZZ)
  return()
endif()

if(RIMUD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RIMUD_FUZZ needs clang (-fsanitize=fuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Every target of the tree gets the instrumentation, so that libFuzzer sees coverage inside
  # the libraries under test and a full build of this tree still links. Deferred to the end
  # of the top-level directory: only then do all targets (tests/*, bench/) exist. The call
  # runs in that directory's scope, so the flags are spelt out inside the function.
  function(rimu_fuzz_instrument_directory dir)
    set(rimu_fuzz_compile -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                          -fno-omit-frame-pointer)
    get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t IN LISTS targets)
      get_target_property(type ${t} TYPE)
      if(type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
        target_compile_options(${t} PRIVATE ${rimu_fuzz_compile})
        if(NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY)$")
          target_link_options(${t} PRIVATE -fsanitize=address,undefined)
        endif()
      endif()
    endforeach()
    get_property(children DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
    foreach(child IN LISTS children)
      rimu_fuzz_instrument_directory("${child}")
    endforeach()
  endfunction()
  function(rimu_fuzz_instrument_tree)
    rimu_fuzz_instrument_directory("${PROJECT_SOURCE_DIR}")
  endfunction()
  cmake_language(DEFER DIRECTORY "${PROJECT_SOURCE_DIR}" CALL rimu_fuzz_instrument_tree)
  add_custom_target(fuzz_targets)
else()
  add_library(rimu_fuzz_replay_main STATIC replay_main.cpp)
  target_link_libraries(rimu_fuzz_replay_main PRIVATE rimud_warnings)
endif()

# rimu_add_fuzz_target(name SOURCES ... LIBS ... [DICT file] [MAX_LEN bytes]): fuzz_<name>, seeded from
# corpus/<name>/. libFuzzer writes what it finds to the build tree's corpus/<name>/ (the
# first directory it is given), never into the committed seeds.
function(rimu_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "DICT;MAX_LEN" "SOURCES;LIBS" ${ARGN})
  set(target fuzz_${name})
  set(seeds "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} rimud_warnings)
  if(RIMUD_FUZZ)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_targets ${target})
    set(work "${CMAKE_CURRENT_BINARY_DIR}/corpus/${name}")
    set(artifacts "${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name}/")
    file(MAKE_DIRECTORY "${work}" "${artifacts}")
    set(options -max_total_time=${RIMUD_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                -print_final_stats=1 -artifact_prefix=${artifacts})
    if(ARG_DICT)
      list(APPEND options -dict=${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
    endif()
    if(ARG_MAX_LEN)
      list(APPEND options -max_len=${ARG_MAX_LEN})
    endif()
    add_test(NAME fuzz_${name} COMMAND ${target} ${options} "${work}" "${seeds}")
    # The committed inputs once each, as libFuzzer runs a list of files (no fuzzing): the
    # regression inputs under the sanitizers in a second or so, apart from the timed run.
    add_test(NAME fuzz_replay_${name}
      COMMAND sh -c "exec \"$0\" -timeout=10 -rss_limit_mb=2048 \"$1\"/*" $<TARGET_FILE:${target}> "${seeds}")
    set_tests_properties(fuzz_${name} fuzz_replay_${name} PROPERTIES
      ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 300)
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz-replay TIMEOUT 60)
  else()
    target_link_libraries(${target} PRIVATE rimu_fuzz_replay_main)
    add_test(NAME fuzz_replay_${name} COMMAND ${target} "${seeds}")
    # The inputs take well under a second; a hang (an input that loops) should not cost minutes.
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz-replay TIMEOUT 60)
  endif()
endfunction()

# Past CandumpReader::kMaxLineLength (4096), so that overlong lines are reached.
rimu_add_fuzz_target(candump SOURCES candump_fuzz.cpp LIBS rimu_candump DICT dict/candump.dict MAX_LEN 16384)
rimu_add_fuzz_target(slcan SOURCES slcan_fuzz.cpp LIBS rimu_transport_codec DICT dict/slcan.dict)
rimu_add_fuzz_target(sample_codec SOURCES sample_codec_fuzz.cpp LIBS rimu_transport_codec)
rimu_add_fuzz_target(request_line SOURCES request_line_fuzz.cpp LIBS rimu_health_server
                     DICT dict/request_line.dict)
# The metrics endpoint's request reader (Beast's HTTP parser and the routing), past its 8 KiB
# header bound.
rimu_add_fuzz_target(metrics_request SOURCES metrics_request_fuzz.cpp LIBS rimu_metrics
                     DICT dict/metrics_request.dict MAX_LEN 12000)
# The configuration and the pipeline, through the daemon's libraries.
rimu_add_fuzz_target(config SOURCES config_fuzz.cpp pipeline_invariants.cpp published_objects.cpp
                     LIBS rimu_daemon_pipeline DICT dict/config.dict)
rimu_add_fuzz_target(pipeline SOURCES pipeline_fuzz.cpp frame_script.cpp pipeline_invariants.cpp
                     published_objects.cpp LIBS rimu_daemon_pipeline)
