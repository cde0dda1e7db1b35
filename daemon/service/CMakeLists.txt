# The daemon's side of systemd and of being started as root: sd_notify/watchdog, privilege drop,
# health transitions as structured journal entries.
pkg_check_modules(RIMU_SERVICE_SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

add_library(rimu_service STATIC
  service_notifier.cpp
  privilege_drop.cpp
  health_journal.cpp)
target_include_directories(rimu_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_service PUBLIC rimu_health PRIVATE PkgConfig::RIMU_SERVICE_SYSTEMD rimud_warnings)
