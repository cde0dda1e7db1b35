# GoogleTest suites and CTest scripts, one folder per area (tests/README.md).
foreach(area alignment candump daemon fdi fuzz layers mc rimuctl robustness scenarios server sim
             system systemd transport)
  add_subdirectory(${area})
endforeach()
