# rimud: configuration, JSON, recorder, pipeline, and end to end through `rimud --replay`.
if(NOT TARGET rimu_daemon_config)
  return()
endif()

rimud_add_gtest(daemon_config_test
  SOURCES config_test.cpp
  LIBS rimu_daemon_config)
