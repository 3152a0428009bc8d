#pragma once
// The console's HTTP + WebSocket server (Boost.Beast over Boost.Asio; TLS through Asio's OpenSSL
// stream): the static page, and on the same port the page's protocol (mimic.console.v1) and
// Foxglove's (foxglove.websocket.v1), chosen by the WebSocket subprotocol (protocol.hpp).
//
// One io thread owns every connection. The public functions are thread-safe: they post to it, so
// the node's DDS thread never waits on a client. Each client has a bounded newest-wins outbox
// (outbox.hpp): a slow or stalled browser loses frames, never slows the caller; a client that does
// not read even its replies, or whose write is stuck for `stall_timeout_s`, is closed.
//
// Access: an access token (when set) is required on every request (query `token=`, or
// `Authorization: Bearer`); a page's WebSocket must come from the page's own origin (a browser
// sends Origin: a web page elsewhere cannot drive the console through the operator's browser).
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mimic/console/protocol.hpp"
#include "mimic/core/expected.hpp"

namespace mimic::console {

struct StaticFile {
  std::string content_type;
  std::string body;
};

struct ServerOptions {
  std::string bind = "127.0.0.1";
  uint16_t port = 8765;                     // 0: any free port (port() tells which)
  std::string token;                        // "" = none required
  std::string tls_cert, tls_key;            // PEM files; both set = TLS only (https / wss)
  std::map<std::string, StaticFile> files;  // by path: "/", "/console.js", ...
  std::string name = "mimic console";
  size_t max_clients = 64;
  size_t max_message_bytes = 64 * 1024;  // largest frame a client may send
  size_t client_queue_bytes = 8 << 20;
  size_t client_queue_frames = 512;
  size_t max_subscriptions = 256;  // Foxglove subscriptions per client
  double stall_timeout_s = 10;     // a write pending this long closes the client
  double idle_timeout_s = 15;      // no frame nor pong for this long closes the client
  int io_nice = 10;                // nice value of the io thread (0 = as the process)
  bool foxglove = true;            // accept foxglove.websocket.v1
  // Origins a Foxglove web app may connect from (besides no Origin and the console's own)
  std::vector<std::string> foxglove_origins = {"https://app.foxglove.dev"};
};

struct ServerStats {
  uint64_t console_clients = 0, foxglove_clients = 0;
  uint64_t accepted = 0;                        // WebSocket clients accepted, ever
  uint64_t refused_auth = 0;                    // wrong / missing token, foreign origin
  uint64_t refused_full = 0;                    // max_clients reached
  uint64_t refused_protocol = 0;                // no / unknown subprotocol, bad upgrade
  uint64_t http_requests = 0, http_errors = 0;  // errors: malformed requests, 4xx
  uint64_t bad_frames = 0;                      // frames that failed to parse (protocol errors)
  uint64_t closed_slow = 0;                     // clients closed for not reading
  uint64_t frames_dropped = 0;                  // newest-wins drops and replacements
  uint64_t bytes_sent = 0;
};

class WebServer {
 public:
  struct Handlers {
    // a page's text frame (on the io thread: queue it, do not block)
    std::function<void(uint64_t client, const std::string& text)> console_text;
    // a Foxglove channel gained (+1) or lost (-1) a subscription (on the io thread)
    std::function<void(uint32_t channel, int delta)> foxglove_interest;
  };
  WebServer(ServerOptions options, Handlers handlers);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Binds, listens and starts the io thread; an error (address in use, bad certificate) otherwise.
  Expected<void> start();
  void stop();
  uint16_t port() const;
  bool tls() const;

  // Adds or replaces files served beside the page (e.g. a calibration session's plots), by path.
  void add_files(std::map<std::string, StaticFile> files);
  // The page's hello, sent first to every new page client (set before start, may change).
  void set_console_hello(std::string json);
  // To every page client; slot != 0: newest wins. The newest state is also sent to new clients.
  void console_broadcast(std::shared_ptr<const std::string> data, bool binary, uint64_t slot,
                         bool keep_for_new_clients);
  // A reply to one page client (dropped if it has gone).
  void console_send(uint64_t client, std::string json);
  // The channel list (the full set: new ones are advertised, vanished ones unadvertised).
  void foxglove_set_channels(std::vector<Channel> channels);
  // One message of a channel to every client subscribed to it (newest wins per subscription).
  void foxglove_publish(uint32_t channel, uint64_t receive_ns,
                        std::shared_ptr<const std::string> payload);

  size_t console_clients() const { return console_clients_.load(); }
  size_t foxglove_clients() const { return foxglove_clients_.load(); }
  ServerStats stats() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::atomic<size_t> console_clients_{0}, foxglove_clients_{0};
};

// Content type by file name extension (.html, .js, .css, .png, .svg, .json, else octet-stream).
std::string content_type_of(const std::string& name);

}  // namespace mimic::console
