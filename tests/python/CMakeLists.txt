# The rimu Python client (python/) with Python's unittest, on Debian's interpreter (the one
# python3-rimu installs into, not whatever python3 is first on PATH).
#   python.client:    against a real rimud (a held and a paced replay serving the socket, the
#                     live daemon's loopback TCP listener), scripted peers for the error paths,
#                     and the example scripts;
#   python.packaging: python/pyproject.toml builds a wheel offline through setuptools.
set(rimu_python_env
  "PYTHONPATH=${PROJECT_SOURCE_DIR}/python" "PYTHONDONTWRITEBYTECODE=1" "RIMUD_BINARY=$<TARGET_FILE:rimud>"
  "RIMU_SAMPLE_LOG=${PROJECT_SOURCE_DIR}/daemon/samples/sample.log" "RIMUD_VERSION=${PROJECT_VERSION}"
  "RIMU_PYTHON_DIR=${PROJECT_SOURCE_DIR}/python" "RIMU_SCHEMA_DIR=${PROJECT_SOURCE_DIR}/schema")
# The wheel does not depend on how rimud was built: once, in the release tree, not again under
# the sanitizers.
set(suites client)
if(NOT RIMUD_SANITIZE)
  list(APPEND suites packaging)
endif()
foreach(suite IN LISTS suites)
  add_test(NAME python.${suite}
    COMMAND /usr/bin/python3 -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p "test_${suite}.py" -v)
  set_tests_properties(python.${suite} PROPERTIES LABELS python TIMEOUT 180 ENVIRONMENT "${rimu_python_env}")
endforeach()
