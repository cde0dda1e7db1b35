# Types shared by the transport (which produces NodeSample) and the alignment (which consumes it).
add_library(rimu_driver_types INTERFACE)
target_include_directories(rimu_driver_types INTERFACE ${PROJECT_SOURCE_DIR})

foreach(child transport alignment)
  rimud_add_subdirectory_if_present(${child})
endforeach()
