#include "clients/web/server.hpp"

#include "clients/web/assets.hpp"
#include "clients/web/metrics.hpp"
#include "clients/web/wire.hpp"
#include "compass/version.hpp"

#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <spdlog/spdlog.h>

#include <deque>
#include <optional>
#include <stdexcept>

namespace compass::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

constexpr std::size_t kHeaderLimit = 8 * 1024;
constexpr std::size_t kBodyLimit = 16 * 1024;
constexpr std::size_t kWsMessageLimit = 16 * 1024;
constexpr int kWsSendBuffer = 256 * 1024;
// The page's Content-Security-Policy: nothing from any other origin, no inline script.
constexpr const char* kCsp = "default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; frame-ancestors 'none'";

std::string endpoint_text(const tcp::endpoint& e) {
  const auto a = e.address();
  return (a.is_v6() ? "[" + a.to_string() + "]" : a.to_string()) + ":" + std::to_string(e.port());
}

std::string peer_of(const tcp::socket& s) {
  boost::system::error_code ec;
  const auto e = s.remote_endpoint(ec);
  return ec ? std::string("?") : endpoint_text(e);
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

// The host part of a Host header ("127.0.0.1:8080", "[::1]:8080", "localhost").
std::string host_part(std::string_view host) {
  if (!host.empty() && host.front() == '[') {
    const auto end = host.find(']');
    return std::string(host.substr(1, end == std::string_view::npos ? std::string_view::npos : end - 1));
  }
  return std::string(host.substr(0, host.find(':')));
}

// On a loopback listener only loopback names are served: a page of another site whose name a DNS
// rebinding points at 127.0.0.1 gets nothing.
bool host_allowed(const Server& server, std::string_view host) {
  if (!server.loopback()) return true;
  const std::string h = host_part(host);
  if (iequals(h, "localhost")) return true;
  boost::system::error_code ec;
  const auto a = asio::ip::make_address(h, ec);
  return !ec && a.is_loopback();
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

const char* content_type(std::string_view name) {
  auto ends = [&](std::string_view suffix) {
    return name.size() >= suffix.size() && name.substr(name.size() - suffix.size()) == suffix;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// One browser's WebSocket.
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, Server& server, std::string peer)
      : ws_(std::move(socket)), server_(server), peer_(std::move(peer)) {}

  ~WsSession() {
    if (registered_) server_.remove(this);
    if (!watching_.empty()) server_.fleet().unwatch(watching_);
  }

  void run(http::request<http::string_body> req) {
    // A small kernel buffer: a stalled browser fills the bounded queue (and is dropped) within
    // seconds instead of hiding megabytes of old state in the socket.
    boost::system::error_code ec;
    beast::get_lowest_layer(ws_).socket().set_option(asio::socket_base::send_buffer_size(kWsSendBuffer), ec);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(kWsMessageLimit);
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::server, "compass-web/" COMPASS_VERSION);
    }));
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  // Queues a message; a browser too far behind is dropped.
  void send(const std::shared_ptr<const std::string>& m) {
    if (closing_) return;
    if (queue_.size() >= server_.settings().max_queue_messages || queued_bytes_ + m->size() > server_.settings().max_queue_bytes) {
      spdlog::warn("browser {}: {} messages ({} bytes) queued, it does not keep up: dropped", peer_, queue_.size(), queued_bytes_);
      server_.count_dropped();
      close_now();
      return;
    }
    queue_.push_back(m);
    queued_bytes_ += m->size();
    if (queue_.size() == 1) write_next();
  }

  bool needs_full_state() const { return !got_state_; }
  void got_full_state() { got_state_ = true; }
  const std::string& watching() const { return watching_; }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) {
      spdlog::warn("browser {}: WebSocket handshake failed: {}", peer_, ec.message());
      return;
    }
    registered_ = true;
    server_.add(this);
    spdlog::info("browser {} connected", peer_);
    send(std::make_shared<const std::string>(hello_message(server_.commands() != nullptr, !server_.settings().token.empty())));
    read_next();
  }

  void read_next() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == websocket::error::closed || ec == asio::error::eof || ec == asio::error::operation_aborted ||
          ec == asio::error::connection_reset)
        spdlog::info("browser {} disconnected", peer_);
      else
        spdlog::warn("browser {}: bad WebSocket input ({}), connection closed", peer_, ec.message());
      closing_ = true;
      return;
    }
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (!ws_.got_text()) return reject("a binary frame (the page sends JSON text)");
    nlohmann::json m = nlohmann::json::parse(text, nullptr, false);
    if (m.is_discarded() || !m.is_object() || !m.contains("op") || !m["op"].is_string())
      return reject("a message that is not a JSON object with an \"op\"");
    const std::string op = m["op"].get<std::string>();
    if (op == "watch") {
      const std::string id = m.value("device", std::string());
      if (!watching_.empty()) server_.fleet().unwatch(watching_);
      watching_ = id;
      if (!watching_.empty()) server_.fleet().watch(watching_);
    } else if (op == "command") {
      on_command(m);
    } else {
      return reject("an unknown op '" + op + "'");
    }
    read_next();
  }

  void on_command(const nlohmann::json& m) {
    auto reply = [this](uint32_t request, const std::string& device, const std::string& kind, const std::string& result,
                        const std::string& message) {
      nlohmann::ordered_json j{{"t", "reply"}, {"request", request}, {"browser_request", browser_request_},
                               {"device", device}, {"kind", kind}, {"result", result}, {"message", message}};
      send(std::make_shared<const std::string>(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
    };
    browser_request_ = m.contains("browser_request") && m["browser_request"].is_number_unsigned() ? m["browser_request"].get<uint64_t>() : 0;
    const std::string device = m.value("device", std::string()), kind = m.value("kind", std::string());
    Commands* commands = server_.commands();
    if (!commands) {
      spdlog::warn("browser {}: command {} to {} refused: compass-web runs without --commands", peer_, kind, device);
      return reply(0, device, kind, "REFUSED", "compass-web runs without --commands");
    }
    const std::string& token = server_.settings().token;
    if (!token.empty() && !constant_time_equal(m.value("token", std::string()), token)) {
      spdlog::warn("browser {}: command {} to {} refused: wrong or missing token", peer_, kind, device);
      return reply(0, device, kind, "REFUSED", "wrong or missing token");
    }
    std::weak_ptr<WsSession> weak = weak_from_this();
    const uint64_t browser_request = browser_request_;
    const std::string error = commands->send(m, peer_, [weak, browser_request](const CommandOutcome& o) {
      auto self = weak.lock();
      if (!self) return;
      self->browser_request_ = browser_request;
      nlohmann::ordered_json j{{"t", "reply"}, {"request", o.request_id}, {"browser_request", browser_request},
                               {"device", o.device_id}, {"kind", o.kind}, {"result", o.result}, {"message", o.message}};
      self->send(std::make_shared<const std::string>(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
    });
    if (!error.empty()) {
      spdlog::warn("browser {}: command {} to {} refused: {}", peer_, kind, device, error);
      reply(0, device, kind, "REFUSED", error);
    }
  }

  void reject(const std::string& what) {
    spdlog::warn("browser {}: {}, connection closed", peer_, what);
    closing_ = true;
    queue_.clear();
    ws_.async_close(websocket::close_code::policy_error, [self = shared_from_this()](beast::error_code) {});
  }

  void close_now() {
    closing_ = true;
    queue_.clear();
    queued_bytes_ = 0;
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

  void write_next() {
    ws_.text(true);
    ws_.async_write(asio::buffer(*queue_.front()), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (self->queue_.empty()) return;  // closed meanwhile
      self->queued_bytes_ -= self->queue_.front()->size();
      self->queue_.pop_front();
      if (ec) {
        self->closing_ = true;
        self->queue_.clear();
        return;
      }
      if (!self->queue_.empty()) self->write_next();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server& server_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  std::size_t queued_bytes_ = 0;
  bool registered_ = false;
  bool closing_ = false;
  bool got_state_ = false;
  std::string watching_;
  uint64_t browser_request_ = 0;
};

// ---------------------------------------------------------------------------------------------
// One HTTP connection: requests one after the other (keep-alive), or an upgrade to /ws.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Server& server) : stream_(std::move(socket)), server_(server) {
    peer_ = peer_of(stream_.socket());
  }

  void run() { read_next(); }

 private:
  void read_next() {
    parser_.emplace();
    parser_->header_limit(kHeaderLimit);
    parser_->body_limit(kBodyLimit);
    stream_.expires_after(server_.settings().http_timeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == asio::error::eof || ec == asio::error::connection_reset) {
      close();
      return;
    }
    if (ec == beast::error::timeout) {
      spdlog::debug("http {}: no request within {} s, closed", peer_, server_.settings().http_timeout.count());
      return;
    }
    if (ec) {
      spdlog::warn("http {}: malformed request ({}), connection closed", peer_, ec.message());
      auto res = std::make_shared<http::response<http::string_body>>(http::status::bad_request, 11);
      res->set(http::field::content_type, "text/plain; charset=utf-8");
      res->body() = "malformed request: " + ec.message() + "\n";
      res->keep_alive(false);
      res->prepare_payload();
      http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code, std::size_t) { self->close(); });
      return;
    }
    handle(parser_->release());
  }

  void handle(http::request<http::string_body> req) {
    const std::string host(req[http::field::host]);
    if (!host_allowed(server_, host)) {
      spdlog::warn("http {}: Host '{}' is not a loopback name on a loopback listener, refused", peer_, host);
      return respond(req, http::status::forbidden, "text/plain; charset=utf-8", "forbidden host\n");
    }
    std::string target(req.target());
    const auto q = target.find('?');
    const std::string path = target.substr(0, q);

    if (websocket::is_upgrade(req)) {
      req.keep_alive(false);  // a refused upgrade ends the connection
      if (path != "/ws") return respond(req, http::status::not_found, "text/plain; charset=utf-8", "not found\n");
      // Browsers send the page's origin; it must be this server as the browser reached it.
      const std::string origin(req[http::field::origin]);
      if (!origin.empty() && !iequals(origin, "http://" + host)) {
        spdlog::warn("http {}: WebSocket from origin '{}' (this server is http://{}), refused", peer_, origin, host);
        return respond(req, http::status::forbidden, "text/plain; charset=utf-8", "cross-origin WebSocket refused\n");
      }
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), server_, peer_)->run(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return respond(req, http::status::method_not_allowed, "text/plain; charset=utf-8", "only GET and HEAD\n");

    const auto now = std::chrono::steady_clock::now();
    if (path == "/metrics")
      return respond(req, http::status::ok, "text/plain; version=0.0.4; charset=utf-8", prometheus_text(server_.fleet(), now));
    if (path == "/api/devices") return respond(req, http::status::ok, "application/json", devices_json(server_.fleet(), now));
    if (path == "/api/server") return respond(req, http::status::ok, "application/json", server_.server_json());
    const Asset* asset = nullptr;
    if (path == "/") asset = find_asset("index.html");
    else if (path.rfind("/device/", 0) == 0 && path.size() > 8) asset = find_asset("device.html");
    else if (path.rfind("/static/", 0) == 0 && path.find('/', 8) == std::string::npos) asset = find_asset(path.substr(8));
    if (!asset) return respond(req, http::status::not_found, "text/plain; charset=utf-8", "not found\n");
    respond(req, http::status::ok, content_type(asset->name), std::string(asset->view()));
  }

  void respond(const http::request<http::string_body>& req, http::status status, const char* type, std::string body) {
    auto res = std::make_shared<http::response<http::string_body>>(status, req.version());
    res->set(http::field::server, "compass-web/" COMPASS_VERSION);
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-cache");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Content-Security-Policy", kCsp);
    res->keep_alive(req.keep_alive());
    const bool head = req.method() == http::verb::head;
    res->body() = std::move(body);
    res->prepare_payload();
    if (head) res->body().clear();
    if (status == http::status::not_found) spdlog::debug("http {}: {} not found", peer_, std::string(req.target()));
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec || !res->keep_alive()) return self->close();
      self->read_next();
    });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  Server& server_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

// ---------------------------------------------------------------------------------------------

Server::Server(asio::io_context& io, Fleet& fleet, Commands* commands, ServerSettings settings)
    : io_(io), fleet_(fleet), commands_(commands), settings_(std::move(settings)), acceptor_(io), timer_(io) {}

Server::~Server() = default;

void Server::start() {
  boost::system::error_code ec;
  const std::string where = endpoint_text(settings_.listen);
  auto fail = [&](const char* step) {
    throw std::runtime_error("cannot listen on " + where + ": " + step + ": " + ec.message());
  };
  acceptor_.open(settings_.listen.protocol(), ec);
  if (ec) fail("socket");
  acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  acceptor_.bind(settings_.listen, ec);
  if (ec) fail("bind");
  acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) fail("listen");
  accept();
  tick();
}

tcp::endpoint Server::local_endpoint() const { return acceptor_.local_endpoint(); }

void Server::accept() {
  acceptor_.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == asio::error::operation_aborted) return;
      spdlog::warn("accept: {}", ec.message());  // e.g. out of file descriptors: keep serving the others
    } else {
      std::make_shared<HttpSession>(std::move(socket), *this)->run();
    }
    accept();
  });
}

void Server::add(WsSession* s) {
  sessions_.insert(s);
  ++browsers_total_;
}

void Server::remove(WsSession* s) { sessions_.erase(s); }

std::string Server::server_json() const {
  nlohmann::ordered_json j{{"version", COMPASS_VERSION},
                           {"listen", endpoint_text(settings_.listen)},
                           {"commands", commands_ != nullptr},
                           {"display_rate_hz", settings_.display_rate_hz},
                           {"browsers", sessions_.size()},
                           {"browsers_total", browsers_total_},
                           {"browsers_dropped", dropped_},
                           {"devices", fleet_.devices().size()}};
  return j.dump();
}

void Server::tick() {
  const auto now = std::chrono::steady_clock::now();
  fleet_.expire(now);
  const std::vector<std::string> gone = fleet_.take_gone();
  for (const auto& id : gone) sent_version_.erase(id);
  std::vector<std::string> changed, all;
  for (const auto& [id, v] : fleet_.devices()) {
    all.push_back(id);
    auto [it, added] = sent_version_.try_emplace(id, v.state_version);
    if (added || it->second != v.state_version) changed.push_back(id);
    it->second = v.state_version;
  }
  auto series = fleet_.take_series();
  if (!sessions_.empty()) {
    auto message = std::make_shared<const std::string>(tick_message(fleet_, changed, gone, now));
    std::shared_ptr<const std::string> full;
    std::map<std::string, std::shared_ptr<const std::string>> series_messages;
    for (const auto& [id, s] : series) series_messages[id] = std::make_shared<const std::string>(series_message(id, s));
    // A session may be dropped (and removed) while sending: iterate over a copy.
    const std::vector<WsSession*> sessions(sessions_.begin(), sessions_.end());
    for (WsSession* s : sessions) {
      if (!sessions_.count(s)) continue;
      if (s->needs_full_state()) {
        if (!full) full = std::make_shared<const std::string>(tick_message(fleet_, all, gone, now));
        s->got_full_state();
        s->send(full);
      } else {
        s->send(message);
      }
      if (!sessions_.count(s) || s->watching().empty()) continue;
      const auto it = series_messages.find(s->watching());
      if (it != series_messages.end()) s->send(it->second);
    }
  }
  timer_.expires_at(timer_.expiry() + std::chrono::nanoseconds(static_cast<int64_t>(1e9 / settings_.display_rate_hz)));
  if (timer_.expiry() < now) timer_.expires_after(std::chrono::nanoseconds(0));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

}  // namespace compass::web
