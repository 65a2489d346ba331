#include "online/foxglove_server.h"

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace freedog {
namespace {

using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";

// JSON Schema pieces of the well-known Foxglove types.
nlohmann::json Number() { return {{"type", "number"}}; }
nlohmann::json Object(nlohmann::json properties) {
  return {{"type", "object"}, {"properties", std::move(properties)}};
}
nlohmann::json Time() { return Object({{"sec", {{"type", "integer"}}}, {"nsec", {{"type", "integer"}}}}); }
nlohmann::json Vector3() { return Object({{"x", Number()}, {"y", Number()}, {"z", Number()}}); }
nlohmann::json Quaternion() {
  return Object({{"x", Number()}, {"y", Number()}, {"z", Number()}, {"w", Number()}});
}
nlohmann::json Pose() { return Object({{"position", Vector3()}, {"orientation", Quaternion()}}); }
nlohmann::json Color() {
  return Object({{"r", Number()}, {"g", Number()}, {"b", Number()}, {"a", Number()}});
}

}  // namespace

std::string FoxglovePoseInFrameSchema() {
  nlohmann::json s = Object({{"timestamp", Time()}, {"frame_id", {{"type", "string"}}}, {"pose", Pose()}});
  s["title"] = "foxglove.PoseInFrame";
  return s.dump();
}

std::string FoxglovePosesInFrameSchema() {
  nlohmann::json s = Object({{"timestamp", Time()},
                             {"frame_id", {{"type", "string"}}},
                             {"poses", {{"type", "array"}, {"items", Pose()}}}});
  s["title"] = "foxglove.PosesInFrame";
  return s.dump();
}

std::string FoxgloveSceneUpdateSchema() {
  const nlohmann::json sphere = Object({{"pose", Pose()}, {"size", Vector3()}, {"color", Color()}});
  const nlohmann::json entity = Object({{"timestamp", Time()},
                                        {"frame_id", {{"type", "string"}}},
                                        {"id", {{"type", "string"}}},
                                        {"lifetime", Time()},
                                        {"frame_locked", {{"type", "boolean"}}},
                                        {"spheres", {{"type", "array"}, {"items", sphere}}}});
  nlohmann::json s =
      Object({{"deletions", {{"type", "array"}}}, {"entities", {{"type", "array"}, {"items", entity}}}});
  s["title"] = "foxglove.SceneUpdate";
  return s.dump();
}

struct FoxgloveServer::Impl {
  Server server;
  std::vector<FoxgloveChannel> channels;
  std::string name;
  std::thread thread;
  std::atomic<uint16_t> port{0};
  // Touched on the server's thread only, except the counts (under the mutex).
  mutable std::mutex mutex;
  std::map<Handle, std::map<uint32_t, uint32_t>, std::owner_less<Handle>> subscriptions;  // sub id -> channel

  void OnOpen(Handle h) {
    nlohmann::json info = {{"op", "serverInfo"},
                           {"name", name},
                           {"capabilities", nlohmann::json::array()},
                           {"metadata", nlohmann::json::object()}};
    server.send(h, info.dump(), websocketpp::frame::opcode::text);
    nlohmann::json advertise = {{"op", "advertise"}, {"channels", nlohmann::json::array()}};
    for (size_t i = 0; i < channels.size(); ++i) {
      advertise["channels"].push_back({{"id", i},
                                       {"topic", channels[i].topic},
                                       {"encoding", "json"},
                                       {"schemaName", channels[i].schema_name},
                                       {"schema", channels[i].schema},
                                       {"schemaEncoding", "jsonschema"}});
    }
    server.send(h, advertise.dump(), websocketpp::frame::opcode::text);
    std::lock_guard<std::mutex> lock(mutex);
    subscriptions[h];
  }
  void OnClose(Handle h) {
    std::lock_guard<std::mutex> lock(mutex);
    subscriptions.erase(h);
  }
  void Status(Handle h, int level, const std::string& message) {
    server.send(h, nlohmann::json({{"op", "status"}, {"level", level}, {"message", message}}).dump(),
                websocketpp::frame::opcode::text);
  }
  void OnMessage(Handle h, Server::message_ptr message) {
    if (message->get_opcode() != websocketpp::frame::opcode::text) {
      Status(h, 2, "this server takes no binary messages (no clientPublish)");
      return;
    }
    const nlohmann::json request = nlohmann::json::parse(message->get_payload(), nullptr, false);
    if (request.is_discarded() || !request.is_object() || !request.contains("op")) {
      Status(h, 2, "not a JSON object with an op");
      return;
    }
    const std::string op = request.value("op", "");
    std::lock_guard<std::mutex> lock(mutex);
    auto& mine = subscriptions[h];
    if (op == "subscribe" && request.contains("subscriptions") && request["subscriptions"].is_array()) {
      for (const nlohmann::json& s : request["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
            !s["id"].is_number_unsigned() || !s["channelId"].is_number_unsigned() ||
            s["channelId"].get<uint64_t>() >= channels.size()) {
          Status(h, 1, "subscribe: an entry without a valid id and channelId was ignored");
          continue;
        }
        mine[s["id"].get<uint32_t>()] = s["channelId"].get<uint32_t>();
      }
    } else if (op == "unsubscribe" && request.contains("subscriptionIds") &&
               request["subscriptionIds"].is_array()) {
      for (const nlohmann::json& id : request["subscriptionIds"]) {
        if (id.is_number_unsigned()) mine.erase(id.get<uint32_t>());
      }
    } else {
      Status(h, 1, "unsupported op '" + op + "'");
    }
  }
  void Send(size_t index, int64_t t_ns, const std::string& json) {
    std::string frame(1 + 4 + 8, '\0');
    frame[0] = 0x01;  // Message Data
    const uint64_t t = static_cast<uint64_t>(t_ns);
    for (int b = 0; b < 8; ++b) frame[5 + b] = static_cast<char>((t >> (8 * b)) & 0xff);
    frame += json;
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [h, subs] : subscriptions) {
      for (const auto& [sub, channel] : subs) {
        if (channel != index) continue;
        for (int b = 0; b < 4; ++b) frame[1 + b] = static_cast<char>((sub >> (8 * b)) & 0xff);
        websocketpp::lib::error_code ec;
        server.send(h, frame, websocketpp::frame::opcode::binary, ec);  // a vanished client: ignored
      }
    }
  }
};

FoxgloveServer::FoxgloveServer(uint16_t port, std::vector<FoxgloveChannel> channels, const std::string& name)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.channels = std::move(channels);
  m.name = name;
  m.server.clear_access_channels(websocketpp::log::alevel::all);
  m.server.clear_error_channels(websocketpp::log::elevel::all);
  m.server.init_asio();
  m.server.set_reuse_addr(true);
  m.server.set_validate_handler([&m](Handle h) {
    Server::connection_ptr c = m.server.get_con_from_hdl(h);
    for (const std::string& p : c->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        c->select_subprotocol(p);
        return true;
      }
    }
    return false;  // not a Foxglove client
  });
  m.server.set_open_handler([&m](Handle h) { m.OnOpen(h); });
  m.server.set_close_handler([&m](Handle h) { m.OnClose(h); });
  m.server.set_fail_handler([&m](Handle h) { m.OnClose(h); });
  m.server.set_message_handler([&m](Handle h, Server::message_ptr msg) { m.OnMessage(h, msg); });
  websocketpp::lib::error_code ec;
  m.server.listen(asio::ip::tcp::endpoint(asio::ip::address_v4::loopback(), port), ec);
  if (ec)
    throw std::runtime_error("foxglove live view: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " +
                             ec.message());
  m.server.start_accept(ec);
  if (ec) throw std::runtime_error("foxglove live view: cannot accept: " + ec.message());
  asio::error_code aec;
  m.port = m.server.get_local_endpoint(aec).port();
  m.thread = std::thread([&m] { m.server.run(); });
}

FoxgloveServer::~FoxgloveServer() {
  Impl& m = *impl_;
  asio::post(m.server.get_io_service(), [&m] {
    websocketpp::lib::error_code ec;
    m.server.stop_listening(ec);
    std::vector<Handle> open;
    {
      std::lock_guard<std::mutex> lock(m.mutex);
      for (const auto& [h, subs] : m.subscriptions) open.push_back(h);
    }
    for (const Handle& h : open) m.server.close(h, websocketpp::close::status::going_away, "", ec);
  });
  // Closing handshakes get a moment, then the loop stops.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

uint16_t FoxgloveServer::port() const { return impl_->port; }

void FoxgloveServer::Publish(size_t index, int64_t t_ns, const std::string& json) {
  Impl* m = impl_.get();
  asio::post(m->server.get_io_service(), [m, index, t_ns, json] { m->Send(index, t_ns, json); });
}

size_t FoxgloveServer::clients() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->subscriptions.size();
}

size_t FoxgloveServer::subscriptions() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  size_t n = 0;
  for (const auto& [h, subs] : impl_->subscriptions) n += subs.size();
  return n;
}

}  // namespace freedog
