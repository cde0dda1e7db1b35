# The units in systemd/, checked with systemd's own offline tools.
set(units_dir ${PROJECT_SOURCE_DIR}/systemd)
set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_units.sh)

add_test(NAME systemd.rimud_service_exposure COMMAND bash ${check} exposure ${units_dir} 2.0)
add_test(NAME systemd.sysusers_creates_rimud COMMAND bash ${check} sysusers ${units_dir})
set_tests_properties(systemd.rimud_service_exposure systemd.sysusers_creates_rimud PROPERTIES LABELS systemd)

# verify needs the ExecStart binary; rimud is built only once the pipeline's layers exist.
if(TARGET rimud)
  add_test(NAME systemd.units_verify COMMAND bash ${check} verify ${units_dir} $<TARGET_FILE:rimud>)
  set_tests_properties(systemd.units_verify PROPERTIES LABELS systemd)
else()
  message(WARNING "tests/systemd: no rimud target in this tree yet; systemd.units_verify is not registered")
endif()

# The example /etc/rimud/rimud.toml: loads, shows every key, each commented value the default.
if(TARGET rimud)
  add_test(NAME systemd.example_config_is_defaults
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_example_config.py $<TARGET_FILE:rimud> ${units_dir}/rimud.toml)
  set_tests_properties(systemd.example_config_is_defaults PROPERTIES LABELS systemd)
endif()

# The QEMU systemd guest (tests/system/systemd) is added from here: tests/system's own
# CMakeLists.txt does not descend into it (yet). If it starts to, this does nothing.
if(NOT TARGET system_systemd_data AND EXISTS ${PROJECT_SOURCE_DIR}/tests/system/systemd/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/system/systemd ${CMAKE_BINARY_DIR}/tests/system/systemd)
endif()
