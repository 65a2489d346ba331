# freedog::online — what freedog-estimator and freedog-replay share: the wire schema
# (proto/freedog.proto, Protocol Buffers), the sensor codec with its checks, and the
# estimator process apart from its ZeroMQ sockets (estimator_process.h).
find_package(Protobuf REQUIRED)

protobuf_generate_cpp(FREEDOG_PROTO_SRCS FREEDOG_PROTO_HDRS proto/freedog.proto)

freedog_add_library(online
  SOURCES
    sensor_codec.cc
    estimator_process.cc
    ${FREEDOG_PROTO_SRCS}
  DEPS
    freedog::estimation
    freedog::datasets
    protobuf::libprotobuf
)
# The generated freedog.pb.h.
target_include_directories(freedog_online PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
