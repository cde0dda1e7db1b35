# The GoogleTest executables: one per test area (tests/<area>/), plus one of their own for
# white-box suites and for tests that replace global operator new. CTest still sees each TEST
# as its own entry (gtest discovery), so fewer executables cost no resolution; what they save
# is a link and a discovery run each (docs/performance.md, "CI time").
#
# Test code is compiled at -O1 (-O0 under the sanitizers) whatever the flavour: the code under
# test keeps the flavour's optimisation (it is built in its own libraries), and the test
# bodies compile about a third faster at -O1 than at -O3, and under ASan + UBSan two to three
# times faster at -O0 than at -O2 (docs/performance.md, "CI time"). GCC 12 warns falsely
# (-Warray-bounds, -Wstringop-overflow) inside libstdc++'s std::string concatenation at -O1
# (GCC bug 105329); those two stay on for the code under test. The heavy headers nearly every
# test includes are precompiled once (rimud_test_pch, tests/CMakeLists.txt) and reused by
# every test executable: the same options on both sides is what lets GCC take the
# precompiled header.
if(RIMUD_SANITIZE)
  set(RIMUD_TEST_COMPILE_OPTIONS -O0)
else()
  set(RIMUD_TEST_COMPILE_OPTIONS -O1 $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-stringop-overflow>)
endif()

# rimud_add_gtest(name SOURCES ... LIBS ... [LABELS ...] [NO_PCH]): NO_PCH for a test
# whose includes must come first (one that defines macros before any header, or counts
# allocations and so must see exactly its own translation units).
function(rimud_add_gtest name)
  cmake_parse_arguments(ARG "NO_PCH" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json
                        Eigen3::Eigen rimud_warnings)
  target_compile_options(${name} PRIVATE ${RIMUD_TEST_COMPILE_OPTIONS})
  if(NOT ARG_NO_PCH)
    target_precompile_headers(${name} REUSE_FROM rimud_test_pch)
  endif()
  # Batches of 8 sources parse the test's includes and instantiate GoogleTest's and json's
  # templates once per batch, not per file (docs/performance.md, "CI time").
  if(RIMUD_TEST_UNITY_BUILD)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

function(rimud_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark rimud_warnings)
endfunction()

# rimud_sanitizer_pch(target HEADER...): under the sanitizers a library's heavy headers are
# parsed once per library instead of once per unit. Only where most units include them: making
# a PCH costs 4-8 s and loading one costs a unit that needs none of it over a second, so for
# most libraries it is a loss (docs/performance.md, "CI time", has the figures). The sanitizer
# flavour only: release compiles each unit from its own includes, so a missing include fails.
function(rimud_sanitizer_pch target)
  if(RIMUD_SANITIZE)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

# rimud_sanitizer_cold_units(TARGET=SOURCE...): under the sanitizers these units compile at -O0.
# They are the command lines (CLI11), parsed once per process: the slowest units of the
# sanitizer build at -O2 (20-29 s each), and no test or guest spends measurable time in them
# (docs/performance.md, "CI time"). SOURCE is relative to the project; TARGET is one that
# builds it (the property applies in that target's directory).
function(rimud_sanitizer_cold_units)
  if(NOT RIMUD_SANITIZE)
    return()
  endif()
  foreach(entry IN LISTS ARGN)
    string(REPLACE "=" ";" pair "${entry}")
    list(GET pair 0 target)
    list(GET pair 1 source)
    set_source_files_properties(${PROJECT_SOURCE_DIR}/${source} TARGET_DIRECTORY ${target}
                                PROPERTIES COMPILE_OPTIONS -O0)
  endforeach()
endfunction()

# rimud_sanitizer_test_harness(DIR LEVEL): under the sanitizers every target DIR and the folders
# below it define that has not chosen its optimisation (rimud_add_gtest's executables and the
# precompiled header they reuse already compile at RIMUD_TEST_COMPILE_OPTIONS) compiles at
# LEVEL: the test support libraries, the fuzz targets' replay executables and the QEMU guests'
# helpers (rimu-frame-capture, rimu-health-verdict, ...). They are harness, not product: their
# loops wait on sockets, pipes and buses, and the code they drive (fdi, drivers, replay,
# daemon, the tools' libraries) is built in its own libraries at the flavour's -O2. ASan and
# UBSan instrument every level alike. Call it once the folders exist (the top CMakeLists.txt);
# docs/performance.md, "CI time", has the figures.
function(rimud_sanitizer_test_harness dir level)
  if(NOT RIMUD_SANITIZE OR level STREQUAL "")
    return()
  endif()
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    get_target_property(options ${target} COMPILE_OPTIONS)
    list(FILTER options INCLUDE REGEX "^-O")
    if(type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$" AND NOT options)
      target_compile_options(${target} PRIVATE ${level})
    endif()
  endforeach()
  get_property(folders DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(folder IN LISTS folders)
    rimud_sanitizer_test_harness("${folder}" ${level})
  endforeach()
endfunction()
