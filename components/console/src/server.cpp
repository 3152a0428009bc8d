// The console's HTTP + WebSocket server (server.hpp): Boost.Beast sessions on one io thread.
#include "mimic/console/server.hpp"

#include <fcntl.h>
#include <openssl/crypto.h>
#include <sys/resource.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <chrono>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <unordered_map>

#include "mimic/console/outbox.hpp"
#include "mimic/core/log.hpp"

namespace mimic::console {

namespace net = boost::asio;
namespace ssl = boost::asio::ssl;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

std::string content_type_of(const std::string& name) {
  auto ends = [&](const char* ext) {
    const size_t n = std::strlen(ext);
    return name.size() >= n && name.compare(name.size() - n, n, ext) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  if (ends(".json")) return "application/json";
  return "application/octet-stream";
}

namespace {

// The query parameter `key` of a request target ("/ws?token=abc&x=1"), percent-decoding only
// what a token may contain; nullopt when absent.
std::optional<std::string> query_param(std::string_view target, std::string_view key) {
  const size_t q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const size_t amp = rest.find('&');
    std::string_view kv = rest.substr(0, amp);
    const size_t eq = kv.find('=');
    if (kv.substr(0, eq) == key) {
      std::string_view v = eq == std::string_view::npos ? std::string_view() : kv.substr(eq + 1);
      auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
      };
      std::string out;
      for (size_t i = 0; i < v.size(); ++i) {
        if (v[i] == '%' && i + 2 < v.size() && hex(v[i + 1]) >= 0 && hex(v[i + 2]) >= 0) {
          out.push_back(static_cast<char>(hex(v[i + 1]) * 16 + hex(v[i + 2])));
          i += 2;
        } else {
          out.push_back(v[i] == '+' ? ' ' : v[i]);
        }
      }
      return out;
    }
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return std::nullopt;
}

std::string_view path_of(std::string_view target) { return target.substr(0, target.find('?')); }

// the token cookie's name carries the port: cookies are not isolated by port (RFC 6265 8.5), so
// two consoles on one host keep theirs apart
std::string cookie_name(uint16_t port) { return "mimic_console_token_" + std::to_string(port); }

bool same_secret(const std::string& a, const std::string& b) {
  return a.size() == b.size() && CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace

// What every WebSocket session offers the server (the io thread calls these).
class WsBase {
 public:
  enum class Kind { console, foxglove };
  virtual ~WsBase() = default;
  virtual void push(Frame f) = 0;
  virtual void close_now() = 0;
  virtual bool stalled(Clock::time_point now) const = 0;
  virtual bool closed() const = 0;
  Kind kind = Kind::console;
  uint64_t id = 0;
  // Foxglove: channel -> subscription ids of this client
  std::unordered_map<uint32_t, std::set<uint32_t>> subs_by_channel;
  std::unordered_map<uint32_t, uint32_t> channel_of_sub;
};

struct WebServer::Impl {
  ServerOptions opt;
  Handlers handlers;
  WebServer* owner = nullptr;
  net::io_context ioc{1};
  std::optional<ssl::context> tls;
  tcp::acceptor acceptor{ioc};
  net::steady_timer sweeper{ioc};
  std::thread thread;
  uint16_t bound_port = 0;
  bool running = false;
  uint64_t next_id = 1;
  size_t http_sessions = 0;  // connections not (yet) upgraded, TLS handshakes included
  net::steady_timer accept_retry{ioc};
  std::unordered_map<uint64_t, std::weak_ptr<WsBase>> clients;  // io thread only
  std::shared_ptr<const std::string> last_state;                // io thread only
  std::map<uint32_t, Channel> channels;                         // io thread only
  std::shared_ptr<const std::string> advertise_all;             // io thread only
  std::string session_id;
  std::atomic<size_t> posted_bytes{0};  // payloads posted to the io thread, not yet handled
  mutable std::mutex mutex;             // hello, stats
  std::string hello;
  ServerStats stats;

  void count(uint64_t ServerStats::*field, uint64_t n = 1) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.*field += n;
  }
  std::string hello_text() {
    std::lock_guard<std::mutex> lock(mutex);
    return hello;
  }

  void accept();
  void sweep();
  // every live session of a kind (io thread)
  template <class F>
  void each(WsBase::Kind kind, F&& f) {
    for (auto it = clients.begin(); it != clients.end();) {
      auto s = it->second.lock();
      if (!s || s->closed()) {
        it = clients.erase(it);
        continue;
      }
      if (s->kind == kind) f(*s);
      ++it;
    }
  }
  void rebuild_advertise() {
    std::vector<const Channel*> list;
    for (const auto& [id, c] : channels) list.push_back(&c);
    advertise_all = std::make_shared<const std::string>(foxglove_advertise(list));
  }
  void attach(const std::shared_ptr<WsBase>& s) {
    clients[s->id] = s;
    if (s->kind == WsBase::Kind::console) {
      owner->console_clients_.fetch_add(1);
      s->push({std::make_shared<const std::string>(hello_text()), false, 0});
      if (last_state) s->push({last_state, false, 1});
    } else {
      owner->foxglove_clients_.fetch_add(1);
      s->push({std::make_shared<const std::string>(foxglove_server_info(opt.name, session_id)),
               false, 0});
      if (!advertise_all) rebuild_advertise();
      s->push({advertise_all, false, 0});
    }
  }
  // Called once per session when it closes; its entry in `clients` goes on the next each() (the
  // caller may be iterating it).
  void detach(WsBase& s) {
    if (s.kind == WsBase::Kind::console) {
      owner->console_clients_.fetch_sub(1);
    } else {
      owner->foxglove_clients_.fetch_sub(1);
      for (const auto& [ch, subs] : s.subs_by_channel)
        for (size_t i = 0; i < subs.size(); ++i)
          if (handlers.foxglove_interest) handlers.foxglove_interest(ch, -1);
      s.subs_by_channel.clear();
      s.channel_of_sub.clear();
    }
  }
  void foxglove_text(WsBase& s, const std::string& text) {
    auto r = parse_foxglove(text);
    auto status = [&](const std::string& m) {
      s.push({std::make_shared<const std::string>(foxglove_status(2, m)), false, 0});
    };
    if (auto* e = std::get_if<std::string>(&r)) {
      count(&ServerStats::bad_frames);
      status(*e);
      return;
    }
    if (auto* sub = std::get_if<Subscribe>(&r)) {
      for (const auto& [sid, ch] : sub->subscriptions) {
        if (channels.count(ch) == 0) {
          status("subscribe: no channel " + std::to_string(ch));
          if (s.closed()) return;
          continue;
        }
        if (s.channel_of_sub.count(sid) != 0) {
          status("subscribe: subscription id " + std::to_string(sid) + " is in use");
          if (s.closed()) return;
          continue;
        }
        if (s.subs_by_channel.count(ch) != 0) {
          status("subscribe: channel " + std::to_string(ch) + " is already subscribed");
          if (s.closed()) return;
          continue;
        }
        if (s.channel_of_sub.size() >= opt.max_subscriptions) {
          status("subscribe: at most " + std::to_string(opt.max_subscriptions) +
                 " subscriptions per client");
          break;
        }
        s.channel_of_sub[sid] = ch;
        s.subs_by_channel[ch].insert(sid);
        if (handlers.foxglove_interest) handlers.foxglove_interest(ch, +1);
      }
      return;
    }
    for (uint32_t sid : std::get<Unsubscribe>(r).ids) {
      auto it = s.channel_of_sub.find(sid);
      if (it == s.channel_of_sub.end()) continue;  // the protocol lets a client repeat it
      auto& set = s.subs_by_channel[it->second];
      set.erase(sid);
      if (set.empty()) s.subs_by_channel.erase(it->second);
      if (handlers.foxglove_interest) handlers.foxglove_interest(it->second, -1);
      s.channel_of_sub.erase(it);
    }
  }
};

namespace {

// ---- WebSocket sessions ------------------------------------------------------------------------

template <class Stream>
class WsSession : public WsBase, public std::enable_shared_from_this<WsSession<Stream>> {
 public:
  WsSession(WebServer::Impl& server, Stream&& stream)
      : server_(server),
        ws_(std::move(stream)),
        outbox_(server.opt.client_queue_bytes, server.opt.client_queue_frames) {}

  template <class Request>
  void start(Request req, const std::string& subprotocol) {
    ws_.read_message_max(server_.opt.max_message_bytes);
    websocket::stream_base::timeout t{};
    t.handshake_timeout = std::chrono::seconds(10);
    t.idle_timeout =
        std::chrono::milliseconds(static_cast<int64_t>(server_.opt.idle_timeout_s * 1e3));
    t.keep_alive_pings = true;
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(t);
    ws_.set_option(websocket::stream_base::decorator(
        [subprotocol, name = server_.opt.name](websocket::response_type& res) {
          res.set(http::field::server, name);
          res.set(http::field::sec_websocket_protocol, subprotocol);
        }));
    ws_.async_accept(req, [self = this->shared_from_this()](beast::error_code ec) {
      if (ec) return self->fail();
      self->attached_ = true;  // before attach(): a close while attaching detaches
      self->server_.attach(self);
      if (self->closed_) return;
      self->read();
      self->write();
    });
  }

  void push(Frame f) override {
    if (closed_) return;
    const auto r = outbox_.push(std::move(f));
    if (r == Outbox::Push::dropped || r == Outbox::Push::replaced)
      server_.count(&ServerStats::frames_dropped);
    if (r == Outbox::Push::overflow) {  // not even its replies are read: let it go
      server_.count(&ServerStats::closed_slow);
      close_now();
      return;
    }
    write();
  }

  void close_now() override {
    if (closed_) return;
    closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).close();
    if (attached_) {
      attached_ = false;
      server_.detach(*this);
    }
  }

  bool closed() const override { return closed_; }
  bool stalled(Clock::time_point now) const override {
    return writing_ &&
           now - write_started_ >
               std::chrono::milliseconds(static_cast<int64_t>(server_.opt.stall_timeout_s * 1e3));
  }

 private:
  void fail() { close_now(); }

  void read() {
    ws_.async_read(in_, [self = this->shared_from_this()](beast::error_code ec, size_t) {
      if (ec) {
        if (ec != websocket::error::closed && ec != net::error::operation_aborted)
          self->server_.count(&ServerStats::bad_frames);
        return self->fail();
      }
      if (!self->ws_.got_text()) {  // neither protocol defines client binary frames
        self->server_.count(&ServerStats::bad_frames);
        if (self->kind == Kind::foxglove)
          self->push({std::make_shared<const std::string>(
                          foxglove_status(2, "binary client messages are not supported")),
                      false, 0});
        else
          self->push({std::make_shared<const std::string>(
                          result_json("", false, "binary frames are not requests")),
                      false, 0});
      } else {
        const std::string text = beast::buffers_to_string(self->in_.data());
        if (self->kind == Kind::console) {
          if (self->server_.handlers.console_text)
            self->server_.handlers.console_text(self->id, text);
        } else {
          self->server_.foxglove_text(*self, text);
        }
      }
      self->in_.consume(self->in_.size());
      if (!self->closed_) self->read();
    });
  }

  void write() {
    if (writing_ || closed_ || !attached_ || outbox_.empty()) return;
    current_ = outbox_.pop();
    writing_ = true;
    write_started_ = Clock::now();
    ws_.binary(current_.binary);
    ws_.async_write(net::buffer(*current_.data),
                    [self = this->shared_from_this()](beast::error_code ec, size_t n) {
                      self->writing_ = false;
                      self->current_ = {};
                      if (ec) return self->fail();
                      self->server_.count(&ServerStats::bytes_sent, n);
                      self->write();
                    });
  }

  WebServer::Impl& server_;
  websocket::stream<Stream> ws_;
  beast::flat_buffer in_;
  Outbox outbox_;
  Frame current_;
  bool writing_ = false, closed_ = false, attached_ = false;
  Clock::time_point write_started_;
};

// ---- HTTP sessions -----------------------------------------------------------------------------

template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  HttpSession(WebServer::Impl& server, Stream&& stream)
      : server_(server), stream_(std::move(stream)) {
    ++server_.http_sessions;
  }
  ~HttpSession() { --server_.http_sessions; }

  // TLS only: the handshake, then the request
  void handshake() {
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(10));
    if constexpr (!std::is_same_v<Stream, beast::tcp_stream>) {
      stream_.async_handshake(ssl::stream_base::server,
                              [self = this->shared_from_this()](beast::error_code e) {
                                if (e) {
                                  self->server_.count(&ServerStats::http_errors);
                                  return self->close();
                                }
                                self->read();
                              });
    }
  }

  void read() {
    parser_.emplace();
    parser_->header_limit(8 * 1024);
    parser_->body_limit(4 * 1024);
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(10));
    http::async_read(stream_, buffer_, *parser_,
                     [self = this->shared_from_this()](beast::error_code ec, size_t) {
                       if (ec) {
                         if (ec != http::error::end_of_stream &&
                             ec != net::error::operation_aborted && ec != beast::error::timeout) {
                           self->server_.count(&ServerStats::http_errors);
                           self->respond_error(http::status::bad_request, "bad request\n", false);
                           return;
                         }
                         return self->close();
                       }
                       self->handle(self->parser_->release());
                     });
  }

 private:
  using Request = http::request<http::string_body>;

  bool authorised(const Request& req) const {
    const std::string& token = server_.opt.token;
    if (token.empty()) return true;
    if (auto q = query_param(req.target(), "token"); q && same_secret(*q, token)) return true;
    auto auth = req.find(http::field::authorization);
    if (auth != req.end()) {
      const std::string_view v = auth->value();
      if (v.substr(0, 7) == "Bearer " && same_secret(std::string(v.substr(7)), token)) return true;
    }
    // the cookie the page got with index.html (its scripts and styles are fetched without the
    // query), HttpOnly and SameSite=Strict: another site's page cannot send it
    for (auto it = req.find(http::field::cookie);
         it != req.end() && it->name() == http::field::cookie; ++it) {
      std::string_view c = it->value();
      while (!c.empty()) {
        const size_t semi = c.find(';');
        std::string_view kv = c.substr(0, semi);
        while (!kv.empty() && kv.front() == ' ') kv.remove_prefix(1);
        const std::string name = cookie_name(server_.bound_port) + "=";
        if (kv.substr(0, name.size()) == name &&
            same_secret(std::string(kv.substr(name.size())), token))
          return true;
        if (semi == std::string_view::npos) break;
        c.remove_prefix(semi + 1);
      }
    }
    return false;
  }

  // Without a token (loopback) the Host must name this machine's loopback: a site whose name was
  // rebound to 127.0.0.1 sends its own name as Host, and is refused (DNS rebinding).
  bool loopback_host(const Request& req) const {
    if (!server_.opt.token.empty()) return true;
    auto h = req.find(http::field::host);
    if (h == req.end()) return false;
    std::string_view host = h->value();
    const std::string port = ":" + std::to_string(server_.bound_port);
    if (host.size() > port.size() && host.substr(host.size() - port.size()) == port)
      host.remove_suffix(port.size());
    return host == "127.0.0.1" || host == "localhost" || host == "[::1]";
  }

  // A browser page's WebSocket must come from the page itself: its Origin names the host it was
  // loaded from. Non-browser clients send no Origin. Foxglove (read-only here) may come from
  // anywhere (app.foxglove.dev, Lichtblick).
  bool same_origin(const Request& req) const {
    auto o = req.find(http::field::origin);
    if (o == req.end()) return true;
    auto h = req.find(http::field::host);
    if (h == req.end()) return false;
    std::string_view origin = o->value();
    const size_t scheme = origin.find("://");
    if (scheme == std::string_view::npos) return false;
    return origin.substr(scheme + 3) == h->value();
  }

  // A Foxglove client: no Origin (the desktop apps, tools), the console's own, or one listed in
  // foxglove_origins (the web apps).
  bool foxglove_origin(const Request& req) const {
    auto o = req.find(http::field::origin);
    if (o == req.end() || same_origin(req)) return true;
    for (const auto& allowed : server_.opt.foxglove_origins)
      if (o->value() == allowed) return true;
    return false;
  }

  void handle(Request req) {
    server_.count(&ServerStats::http_requests);
    if (websocket::is_upgrade(req)) return upgrade(std::move(req));
    if (!loopback_host(req)) {
      server_.count(&ServerStats::refused_auth);
      return respond_error(http::status::forbidden,
                           "Host must be 127.0.0.1, localhost or [::1] (no token: loopback only)\n",
                           false);
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      server_.count(&ServerStats::http_errors);
      return respond_error(http::status::method_not_allowed, "GET or HEAD only\n",
                           req.keep_alive());
    }
    if (!authorised(req)) {
      server_.count(&ServerStats::refused_auth);
      return respond_error(http::status::unauthorized,
                           "access token required: open the URL the console printed "
                           "(http://host:port/?token=...)\n",
                           false);
    }
    std::string path(path_of(req.target()));
    if (path == "/index.html") path = "/";
    auto it = server_.opt.files.find(path);
    if (it == server_.opt.files.end()) {
      server_.count(&ServerStats::http_errors);
      return respond_error(http::status::not_found, "not found\n", req.keep_alive());
    }
    auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req.version());
    res->set(http::field::server, server_.opt.name);
    res->set(http::field::content_type, it->second.content_type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Content-Security-Policy",
             "default-src 'self'; img-src 'self' blob: data:; connect-src 'self' ws: wss:; "
             "frame-ancestors 'none'");
    if (req.method() == http::verb::get) res->body() = it->second.body;
    res->prepare_payload();
    if (req.method() == http::verb::head) res->content_length(it->second.body.size());
    if (!server_.opt.token.empty())
      res->set(http::field::set_cookie, cookie_name(server_.bound_port) + "=" + server_.opt.token +
                                            "; Path=/; HttpOnly; SameSite=Strict" +
                                            (server_.tls ? "; Secure" : ""));
    res->keep_alive(req.keep_alive());
    send(res);
  }

  void upgrade(Request req) {
    // the subprotocol: the first of the client's list this server speaks
    std::string chosen;
    auto p = req.find(http::field::sec_websocket_protocol);
    if (p != req.end()) {
      std::string_view list = p->value();
      while (!list.empty() && chosen.empty()) {
        const size_t comma = list.find(',');
        std::string_view item = list.substr(0, comma);
        while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
        while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
        if (item == kConsoleSubprotocol || item == kFoxgloveSubprotocol) chosen = item;
        if (comma == std::string_view::npos) break;
        list.remove_prefix(comma + 1);
      }
    }
    const std::string_view path = path_of(req.target());
    if (chosen.empty() || (path != "/" && path != "/ws")) {
      server_.count(&ServerStats::refused_protocol);
      return respond_error(http::status::bad_request,
                           std::string("WebSocket: path / or /ws, subprotocol ") +
                               kConsoleSubprotocol + " or " + kFoxgloveSubprotocol + "\n",
                           false);
    }
    if (chosen == kFoxgloveSubprotocol && !server_.opt.foxglove) {
      server_.count(&ServerStats::refused_protocol);
      return respond_error(http::status::bad_request, "the Foxglove protocol is off\n", false);
    }
    if (!loopback_host(req) || !authorised(req) ||
        (chosen == kConsoleSubprotocol ? !same_origin(req) : !foxglove_origin(req))) {
      server_.count(&ServerStats::refused_auth);
      return respond_error(http::status::unauthorized,
                           authorised(req) ? "foreign origin or host\n" : "access token required\n",
                           false);
    }
    if (server_.owner->console_clients() + server_.owner->foxglove_clients() >=
        server_.opt.max_clients) {
      server_.count(&ServerStats::refused_full);
      return respond_error(http::status::service_unavailable, "too many clients\n", false);
    }
    server_.count(&ServerStats::accepted);
    auto ws = std::make_shared<WsSession<Stream>>(server_, std::move(stream_));
    ws->kind = chosen == kConsoleSubprotocol ? WsBase::Kind::console : WsBase::Kind::foxglove;
    ws->id = server_.next_id++;
    ws->start(std::move(req), chosen);
  }

  void respond_error(http::status st, std::string body, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(st, 11);
    res->set(http::field::server, server_.opt.name);
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->body() = std::move(body);
    res->keep_alive(keep_alive);
    res->prepare_payload();
    send(res);
  }

  void send(const std::shared_ptr<http::response<http::string_body>>& res) {
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(10));
    http::async_write(stream_, *res,
                      [self = this->shared_from_this(), res](beast::error_code ec, size_t) {
                        if (ec || !res->keep_alive()) return self->close();
                        self->read();
                      });
  }

  void close() {
    beast::error_code ec;
    beast::get_lowest_layer(stream_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(stream_).close();
  }

  WebServer::Impl& server_;
  Stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace

void WebServer::Impl::accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (ec) {  // e.g. out of file descriptors: try again shortly instead of spinning
      count(&ServerStats::http_errors);
      accept_retry.expires_after(std::chrono::milliseconds(100));
      accept_retry.async_wait([this](beast::error_code e) {
        if (!e) accept();
      });
      return;
    }
    beast::error_code ignored;
    if (http_sessions >= 2 * opt.max_clients + 16) {  // connections that never upgrade are bounded
      count(&ServerStats::refused_full);
      socket.close(ignored);
      accept();
      return;
    }
    socket.set_option(tcp::no_delay(true), ignored);
    ::fcntl(socket.native_handle(), F_SETFD, FD_CLOEXEC);  // not inherited by the tools it runs
    if (tls) {
      auto session = std::make_shared<HttpSession<beast::ssl_stream<beast::tcp_stream>>>(
          *this, beast::ssl_stream<beast::tcp_stream>(beast::tcp_stream(std::move(socket)), *tls));
      session->handshake();
    } else {
      std::make_shared<HttpSession<beast::tcp_stream>>(*this, beast::tcp_stream(std::move(socket)))
          ->read();
    }
    accept();
  });
}

void WebServer::Impl::sweep() {
  sweeper.expires_after(std::chrono::seconds(1));
  sweeper.async_wait([this](beast::error_code ec) {
    if (ec) return;
    const auto now = Clock::now();
    std::vector<std::shared_ptr<WsBase>> stuck;
    for (auto& [id, w] : clients)
      if (auto s = w.lock(); s && s->stalled(now)) stuck.push_back(s);
    for (auto& s : stuck) {
      count(&ServerStats::closed_slow);
      s->close_now();
    }
    sweep();
  });
}

WebServer::WebServer(ServerOptions options, Handlers handlers) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  impl_->handlers = std::move(handlers);
  impl_->owner = this;
  impl_->session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
}

WebServer::~WebServer() { stop(); }

Expected<void> WebServer::start() {
  Impl& s = *impl_;
  try {
    if (!s.opt.tls_cert.empty() || !s.opt.tls_key.empty()) {
      if (s.opt.tls_cert.empty() || s.opt.tls_key.empty())
        return fail("TLS needs both a certificate and a key");
      s.tls.emplace(ssl::context::tls_server);
      s.tls->set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                         ssl::context::no_sslv3 | ssl::context::no_tlsv1 |
                         ssl::context::no_tlsv1_1);
      s.tls->use_certificate_chain_file(s.opt.tls_cert);
      s.tls->use_private_key_file(s.opt.tls_key, ssl::context::pem);
    }
    const auto address = net::ip::make_address(s.opt.bind);
    tcp::endpoint ep(address, s.opt.port);
    s.acceptor.open(ep.protocol());
    s.acceptor.set_option(net::socket_base::reuse_address(true));
    s.acceptor.bind(ep);
    s.acceptor.listen(net::socket_base::max_listen_connections);
    s.bound_port = s.acceptor.local_endpoint().port();
  } catch (const std::exception& e) {
    return fail(std::string(e.what()));
  }
  s.accept();
  s.sweep();
  s.running = true;
  s.thread = std::thread([&s] {
    // serving pages and Foxglove clients (JSON, video, CDR to dozens of sockets) yields the CPU to
    // everything else on a shared host: the control path's processes run at nice 0
    if (s.opt.io_nice != 0 &&
        setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), s.opt.io_nice) != 0)
      log().warn("console server: cannot set the io thread's nice to {}", s.opt.io_nice);
    for (;;) {
      try {
        s.ioc.run();
        return;
      } catch (const std::exception& e) {  // a handler threw: log it, keep serving
        log().error("console server: {}", e.what());
      }
    }
  });
  return {};
}

void WebServer::stop() {
  Impl& s = *impl_;
  if (!s.running) return;
  s.running = false;
  net::post(s.ioc, [&s] {
    beast::error_code ec;
    s.acceptor.close(ec);
    s.sweeper.cancel();
    std::vector<std::shared_ptr<WsBase>> all;
    for (auto& [id, w] : s.clients)
      if (auto c = w.lock()) all.push_back(c);
    for (auto& c : all) c->close_now();
    s.ioc.stop();  // after the cleanup, so every client got its close
  });
  if (s.thread.joinable()) s.thread.join();
}

uint16_t WebServer::port() const { return impl_->bound_port; }
bool WebServer::tls() const { return impl_->tls.has_value(); }

void WebServer::add_files(std::map<std::string, StaticFile> files) {
  net::post(impl_->ioc, [this, files = std::move(files)]() mutable {
    for (auto& [path, f] : files) impl_->opt.files[path] = std::move(f);
  });
}

void WebServer::set_console_hello(std::string json) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->hello = std::move(json);
}

void WebServer::console_broadcast(std::shared_ptr<const std::string> data, bool binary,
                                  uint64_t slot, bool keep_for_new_clients) {
  if (binary && impl_->posted_bytes.load() > impl_->opt.client_queue_bytes * 2) {
    impl_->count(&ServerStats::frames_dropped);
    return;
  }
  impl_->posted_bytes.fetch_add(data->size());
  net::post(impl_->ioc, [this, data = std::move(data), binary, slot, keep_for_new_clients] {
    impl_->posted_bytes.fetch_sub(data->size());
    if (keep_for_new_clients) impl_->last_state = data;
    impl_->each(WsBase::Kind::console, [&](WsBase& s) { s.push({data, binary, slot}); });
  });
}

void WebServer::console_send(uint64_t client, std::string json) {
  net::post(impl_->ioc,
            [this, client, data = std::make_shared<const std::string>(std::move(json))] {
              auto it = impl_->clients.find(client);
              if (it == impl_->clients.end()) return;
              if (auto s = it->second.lock()) s->push({data, false, 0});
            });
}

void WebServer::foxglove_set_channels(std::vector<Channel> channels) {
  net::post(impl_->ioc, [this, channels = std::move(channels)] {
    Impl& s = *impl_;
    std::vector<uint32_t> gone;
    std::vector<const Channel*> added;
    std::set<uint32_t> now;
    for (const auto& c : channels) now.insert(c.id);
    for (const auto& [id, c] : s.channels)
      if (now.count(id) == 0) gone.push_back(id);
    for (uint32_t id : gone) s.channels.erase(id);
    for (const auto& c : channels) {
      if (s.channels.count(c.id) != 0) continue;
      added.push_back(&s.channels.emplace(c.id, c).first->second);
    }
    if (gone.empty() && added.empty()) return;
    s.rebuild_advertise();
    auto adv =
        added.empty() ? nullptr : std::make_shared<const std::string>(foxglove_advertise(added));
    auto unadv =
        gone.empty() ? nullptr : std::make_shared<const std::string>(foxglove_unadvertise(gone));
    s.each(WsBase::Kind::foxglove, [&](WsBase& c) {
      for (uint32_t id : gone) {  // subscriptions of a vanished channel end with it
        auto it = c.subs_by_channel.find(id);
        if (it == c.subs_by_channel.end()) continue;
        for (uint32_t sid : it->second) {
          c.channel_of_sub.erase(sid);
          if (s.handlers.foxglove_interest) s.handlers.foxglove_interest(id, -1);
        }
        c.subs_by_channel.erase(it);
      }
      if (unadv) c.push({unadv, false, 0});
      if (adv) c.push({adv, false, 0});
    });
  });
}

void WebServer::foxglove_publish(uint32_t channel, uint64_t receive_ns,
                                 std::shared_ptr<const std::string> payload) {
  // the io thread (nice 10) may fall behind the node: what waits for it is bounded
  if (impl_->posted_bytes.load() > impl_->opt.client_queue_bytes * 2) {
    impl_->count(&ServerStats::frames_dropped);
    return;
  }
  impl_->posted_bytes.fetch_add(payload->size());
  net::post(impl_->ioc, [this, channel, receive_ns, payload = std::move(payload)] {
    impl_->posted_bytes.fetch_sub(payload->size());
    impl_->each(WsBase::Kind::foxglove, [&](WsBase& c) {
      auto it = c.subs_by_channel.find(channel);
      if (it == c.subs_by_channel.end()) return;
      for (uint32_t sid : it->second) {
        auto frame = std::make_shared<const std::string>(foxglove_message(
            sid, receive_ns, reinterpret_cast<const uint8_t*>(payload->data()), payload->size()));
        c.push({frame, true, (uint64_t{1} << 32) | sid});
      }
    });
  });
}

ServerStats WebServer::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  ServerStats s = impl_->stats;
  s.console_clients = console_clients_.load();
  s.foxglove_clients = foxglove_clients_.load();
  return s;
}

}  // namespace mimic::console
