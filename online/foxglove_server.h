// A live view that Foxglove opens: a server of the Foxglove WebSocket protocol v1
// (subprotocol "foxglove.websocket.v1", https://github.com/foxglove/ws-protocol, docs/spec.md)
// on 127.0.0.1, built on websocketpp with standalone asio. On connection it sends serverInfo
// and advertises its channels (JSON encoding, Foxglove's well-known schemas); a client
// subscribes to channels by id and then receives Message Data frames (opcode 0x01, its
// subscription id and the message's time as little-endian uint32 and uint64, the JSON).
//
// The server runs its own thread: Publish only queues the message to it and returns, so the
// estimator's output never waits for a viewer, and a slow or vanished viewer costs nothing
// but its own messages.
#ifndef FREEDOG_ONLINE_FOXGLOVE_SERVER_H_
#define FREEDOG_ONLINE_FOXGLOVE_SERVER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace freedog {

struct FoxgloveChannel {
  std::string topic;        // "/pose"
  std::string schema_name;  // "foxglove.PoseInFrame"
  std::string schema;       // its JSON Schema (schemaEncoding "jsonschema")
};

class FoxgloveServer {
 public:
  // Listens on 127.0.0.1:port (0: a free port, see port()). Throws std::runtime_error naming
  // the port when it cannot listen.
  FoxgloveServer(uint16_t port, std::vector<FoxgloveChannel> channels, const std::string& name);
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  uint16_t port() const;
  // Queues `json` on channel `index` (the constructor's order) for every client subscribed to
  // it, stamped t_ns. Returns at once.
  void Publish(size_t index, int64_t t_ns, const std::string& json);
  // Clients connected now, and how many subscriptions they hold.
  size_t clients() const;
  size_t subscriptions() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The JSON Schemas of the well-known Foxglove schemas this project publishes:
// foxglove.PoseInFrame, foxglove.PosesInFrame, foxglove.SceneUpdate (spheres only).
std::string FoxglovePoseInFrameSchema();
std::string FoxglovePosesInFrameSchema();
std::string FoxgloveSceneUpdateSchema();

}  // namespace freedog

#endif  // FREEDOG_ONLINE_FOXGLOVE_SERVER_H_
