# The daemon's side of systemd and of being started as root: sd_notify/watchdog, privilege drop.
pkg_check_modules(RIMU_SERVICE_SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_library(rimu_service STATIC
  service_notifier.cpp
  privilege_drop.cpp)
target_include_directories(rimu_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_service PRIVATE PkgConfig::RIMU_SERVICE_SYSTEMD rimud_warnings)
