# rimu-mc: the generator, the trial model, the runner, the command line, and the binary itself.
rimud_add_gtest(mc_trial_random_test SOURCES trial_random_test.cpp LIBS rimu_mc LABELS mc)
rimud_add_gtest(mc_trial_model_test SOURCES trial_model_test.cpp LIBS rimu_mc LABELS mc)
rimud_add_gtest(mc_monte_carlo_test SOURCES monte_carlo_test.cpp LIBS rimu_mc LABELS mc)
rimud_add_gtest(mc_argument_parsing_test SOURCES argument_parsing_test.cpp LIBS rimu_mc LABELS mc)
rimud_add_gtest(mc_command_line_test SOURCES command_line_test.cpp LIBS rimu_mc LABELS mc)

# Runs the installed-style binary as a child process: exit codes, stdout and stderr as a
# shell sees them.
rimud_add_gtest(mc_binary_test SOURCES binary_test.cpp LIBS rimu_mc LABELS mc)
add_dependencies(mc_binary_test rimu-mc)
target_compile_definitions(mc_binary_test PRIVATE RIMU_MC_BINARY="$<TARGET_FILE:rimu-mc>")

rimud_add_gtest(mc_reproduction_report_test SOURCES reproduction_report_test.cpp LIBS rimu_mc LABELS mc)
