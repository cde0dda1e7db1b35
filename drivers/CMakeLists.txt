# Types shared by the transport (which produces NodeSample) and the alignment (which consumes it).
add_library(rimu_driver_types INTERFACE)
target_include_directories(rimu_driver_types INTERFACE ${PROJECT_SOURCE_DIR})

add_subdirectory(transport)
add_subdirectory(alignment)
