# rimu-mc: the generator, the trial model, the runner, the command line, the reproduction
# report, and the binary itself run as a child process (exit codes, stdout and stderr as a
# shell sees them).
rimud_add_gtest(mc_test
  SOURCES trial_random_test.cpp trial_model_test.cpp monte_carlo_test.cpp argument_parsing_test.cpp
          command_line_test.cpp binary_test.cpp reproduction_report_test.cpp online_healthy_test.cpp
  LIBS rimu_mc
  LABELS mc)
add_dependencies(mc_test rimu-mc)
target_compile_definitions(mc_test PRIVATE RIMU_MC_BINARY="$<TARGET_FILE:rimu-mc>")
