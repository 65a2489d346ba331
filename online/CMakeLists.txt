# freedog::online — what freedog-estimator and freedog-replay share: the wire schema
# (proto/freedog.proto, Protocol Buffers), the sensor codec with its checks, and the
# estimator process apart from its ZeroMQ sockets (estimator_process.h).
find_package(Protobuf REQUIRED)
# The Foxglove live view: websocketpp (header-only) on standalone asio (header-only).
find_path(WEBSOCKETPP_INCLUDE_DIR websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(Threads REQUIRED)

protobuf_generate_cpp(FREEDOG_PROTO_SRCS FREEDOG_PROTO_HDRS proto/freedog.proto)

freedog_add_library(online
  SOURCES
    sensor_codec.cc
    estimator_process.cc
    foxglove_server.cc
    live_view.cc
    ${FREEDOG_PROTO_SRCS}
  DEPS
    freedog::estimation
    freedog::datasets
    freedog::kinematics
    protobuf::libprotobuf
    nlohmann_json::nlohmann_json
    Threads::Threads
)
# The generated freedog.pb.h.
target_include_directories(freedog_online PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(freedog_online PRIVATE ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_compile_definitions(freedog_online PRIVATE ASIO_STANDALONE)
