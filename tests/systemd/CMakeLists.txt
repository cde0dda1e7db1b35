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
