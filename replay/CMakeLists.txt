# Recorded logs and playing them back: the candump format, log and journal replay, the virtual
# source. Depends on drivers/ only.
add_subdirectory(candump)

find_package(nlohmann_json 3 REQUIRED)

# Replays (candump log, health journal) in the io_context, through virtual sources.
add_library(rimu_replay STATIC
  iso_time.cpp
  virtual_source.cpp
  playback_pacer.cpp
  log_feed.cpp
  log_replay.cpp
  journal_replay.cpp)
target_include_directories(rimu_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rimu_replay
  PUBLIC rimu_transport rimu_candump rimu_health_protocol nlohmann_json::nlohmann_json
  PRIVATE rimud_warnings Threads::Threads)
