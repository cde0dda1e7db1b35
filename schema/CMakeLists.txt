# The JSON Schemas of the health socket's messages (docs/protocol.md), installed with the daemon
# for clients and integrators to validate against: share/rimud/schema/.
file(GLOB rimu_schema_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.schema.json)
install(FILES ${rimu_schema_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/rimud/schema)
