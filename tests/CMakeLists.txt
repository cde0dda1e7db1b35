# The precompiled header every test executable reuses (cmake/RimudHelpers.cmake, rimud_add_gtest).
find_package(nlohmann_json 3 REQUIRED)
file(WRITE ${CMAKE_BINARY_DIR}/rimud_test_pch.cpp "// The translation unit rimud_test_pch's header is compiled with.\n")
add_library(rimud_test_pch OBJECT ${CMAKE_BINARY_DIR}/rimud_test_pch.cpp)
target_link_libraries(rimud_test_pch PRIVATE GTest::gtest nlohmann_json::nlohmann_json Eigen3::Eigen rimud_warnings)
target_compile_options(rimud_test_pch PRIVATE ${RIMUD_TEST_COMPILE_OPTIONS})
target_precompile_headers(rimud_test_pch PRIVATE
  <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Dense>
  <algorithm> <chrono> <cstdint> <filesystem> <fstream> <functional> <map> <memory> <optional>
  <sstream> <string> <string_view> <thread> <vector>)

# GoogleTest suites and CTest scripts, one folder per area (tests/README.md).
foreach(area alignment cal candump completion daemon fdi fuzz layers man mc metrics package python rimuctl robustness
             scenarios schema scripts server sim stat system systemd transport)
  add_subdirectory(${area})
endforeach()
