# The units in systemd/, checked with systemd's own offline tools.
set(units_dir ${PROJECT_SOURCE_DIR}/systemd)
set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_units.sh)

add_test(NAME systemd.rimud_service_exposure COMMAND bash ${check} exposure ${units_dir} 2.0)
add_test(NAME systemd.sysusers_creates_rimud COMMAND bash ${check} sysusers ${units_dir})
set_tests_properties(systemd.rimud_service_exposure systemd.sysusers_creates_rimud PROPERTIES LABELS systemd)

# verify needs the ExecStart binary.
add_test(NAME systemd.units_verify COMMAND bash ${check} verify ${units_dir} $<TARGET_FILE:rimud>)
set_tests_properties(systemd.units_verify PROPERTIES LABELS systemd)

# The example /etc/rimud/rimud.toml: loads, shows every key, each commented value the default.
add_test(NAME systemd.example_config_is_defaults
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_example_config.py $<TARGET_FILE:rimud> ${units_dir}/rimud.toml)
set_tests_properties(systemd.example_config_is_defaults PROPERTIES LABELS systemd)
