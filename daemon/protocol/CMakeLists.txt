# The health socket's protocol constants (docs/protocol.md), shared by the server and rimuctl:
# header-only, so the client links the protocol and never the server.
add_library(rimu_health_protocol INTERFACE)
target_include_directories(rimu_health_protocol INTERFACE ${PROJECT_SOURCE_DIR})
