# The pure half: sample frame codec, CAN ID map, bus state, slcan parser/encoder, routing.
add_library(rimu_transport_codec STATIC
  node_id_map.cpp
  bus_state.cpp
  sample_codec.cpp
  slcan_parser.cpp
  slcan_encoder.cpp
  sample_router.cpp)
target_link_libraries(rimu_transport_codec PUBLIC rimu_driver_types PRIVATE rimud_warnings)

# The I/O half: frame sources in one Boost.Asio io_context.
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
add_library(rimu_transport STATIC
  frame_source.cpp
  reopening_source.cpp
  socketcan_receive.cpp
  socketcan_source.cpp
  serial_slcan_source.cpp
  device_access.cpp)
target_link_libraries(rimu_transport
  PUBLIC rimu_transport_codec Boost::headers Threads::Threads
  PRIVATE PkgConfig::LIBSERIALPORT rimud_warnings)
