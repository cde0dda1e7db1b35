# Google Benchmark programs, one folder per area (bench/README.md).
foreach(area alignment daemon fdi mc server sim transport)
  add_subdirectory(${area})
endforeach()
