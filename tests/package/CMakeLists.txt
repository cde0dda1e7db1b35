# The Debian packages from this build tree (scripts/package-deb.sh): what they hold and what
# lintian says of them. A packaged sanitizer build would be no package anyone installs:
# release flavour only, like the systemd guest.
if(RIMUD_SANITIZE OR RIMUD_FUZZ)
  return()
endif()
# package.build makes them once per run, for package.deb and for the systemd guest
# (tests/system/systemd, FIXTURES_REQUIRED rimud_package, --deb-dir this directory).
set(package_dir ${CMAKE_BINARY_DIR}/tests/package/deb)
add_test(NAME package.build COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/package-deb.sh ${CMAKE_BINARY_DIR} ${package_dir})
# COST: the systemd guest, the release flavour's longest test, waits for it, so it starts first.
set_tests_properties(package.build PROPERTIES LABELS package TIMEOUT 600 FIXTURES_SETUP rimud_package COST 200)
add_test(NAME package.deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${package_dir} --prebuilt)
set_tests_properties(package.deb PROPERTIES LABELS package TIMEOUT 600 FIXTURES_REQUIRED rimud_package)
