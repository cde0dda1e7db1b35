# The Debian packages from this build tree (scripts/package-deb.sh): what they hold and what
# lintian says of them. A packaged sanitizer build would be no package anyone installs:
# release flavour only, like the systemd guest.
if(RIMUD_SANITIZE OR RIMUD_FUZZ)
  return()
endif()
add_test(NAME package.deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_deb.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/deb)
set_tests_properties(package.deb PROPERTIES LABELS package TIMEOUT 600)
