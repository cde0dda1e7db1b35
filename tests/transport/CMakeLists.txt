# Black-box tests of the public API: the pure codec, bus state, slcan, routing, backoff; the
# sources in a real io_context (virtual source over socketpairs, SocketCAN and serial on a
# machine without CAN or UART).
rimud_add_gtest(transport_test
  SOURCES node_id_map_test.cpp sample_codec_test.cpp bus_state_test.cpp slcan_test.cpp
          sample_router_test.cpp retry_backoff_test.cpp virtual_source_test.cpp device_source_test.cpp
          device_access_test.cpp reopening_source_test.cpp
  LIBS rimu_transport_codec rimu_transport rimu_replay)

# White-box: the recvmsg / control-message / kernel-struct layer of the SocketCAN source.
rimud_add_gtest(transport_socketcan_whitebox_test
  SOURCES socketcan_receive_whitebox_test.cpp
  LIBS rimu_transport)
