#include "flockmap/monitor/live_view.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <thread>
#include <utility>

#include <fmt/format.h>
#include <httplib.h>
#include <spdlog/spdlog.h>

#include "flockmap/monitor/live_snapshot.hpp"
#include "live_page.hpp"

namespace flockmap::monitor {

namespace {

using Clock = std::chrono::steady_clock;

// An event stream with nothing new sends a comment this often, so a client that went away is
// noticed (the write fails) and proxies keep the connection open.
constexpr std::chrono::seconds kHeartbeat{2};
constexpr std::size_t kMaxPayload = 4096;  // nothing here takes a body
constexpr std::size_t kMaxHeaders = 100;   // a browser sends about 15
constexpr int kSpareThreads = 4;           // beyond the event streams: page, snapshot, keep-alive

bool known_path(const std::string& path) {
  return path == "/" || path == "/events" || path == "/snapshot";
}

const char* reason_phrase(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 408:
      return "Request Timeout";
    case 413:
      return "Payload Too Large";
    case 414:
      return "URI Too Long";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 503:
      return "Service Unavailable";
    default:
      return "Error";
  }
}

void plain_error(httplib::Response& res, const std::string& detail = {}) {
  std::string body = fmt::format("{} {}\n", res.status, reason_phrase(res.status));
  if (!detail.empty()) body += detail + "\n";
  res.set_content(body, "text/plain; charset=utf-8");
}

std::string shown(const HttpEndpoint& at) {
  const bool v6 = at.host.find(':') != std::string::npos;
  return fmt::format(v6 ? "[{}]:{}" : "{}:{}", at.host, at.port);
}

// Why binding `at` fails, found by trying it with a plain socket (cpp-httplib only says that
// it did).
std::string bind_failure(const HttpEndpoint& at) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string port = std::to_string(at.port);
  const int rc = getaddrinfo(at.host.c_str(), port.c_str(), &hints, &found);
  if (rc != 0) return fmt::format("unknown address '{}' ({})", at.host, gai_strerror(rc));
  int err = 0;
  const int sock = socket(found->ai_family, found->ai_socktype, found->ai_protocol);
  if (sock < 0) {
    err = errno;
  } else {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (bind(sock, found->ai_addr, found->ai_addrlen) != 0 || listen(sock, 1) != 0) err = errno;
    close(sock);
  }
  freeaddrinfo(found);
  switch (err) {
    case EADDRINUSE:
      return "the port is in use (another monitor or program listens there)";
    case EADDRNOTAVAIL:
      return "not an address of this computer";
    case EACCES:
      return "permission denied (ports below 1024 need privileges)";
    case 0:
      return "cannot listen there";
    default:
      return std::strerror(err);
  }
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_wildcard(const HttpEndpoint& at) { return at.host == "0.0.0.0" || at.host == "::"; }

// "name:port" as a Host header has it: lower case, an IPv6 address in brackets.
std::string host_key(const std::string& name, int port) {
  const bool v6 = name.find(':') != std::string::npos;
  return fmt::format(v6 ? "[{}]:{}" : "{}:{}", lower(name), port);
}

// A Host header value with its port (80 if it names none), lower case; "" if malformed.
std::string normalised_host(const std::string& header) {
  std::string h = lower(header);
  if (h.empty()) return "";
  const auto close = h.rfind(']');
  const auto colon = h.rfind(':');
  const bool has_port = colon != std::string::npos && (close == std::string::npos || colon > close);
  if (!has_port) h += ":80";
  return h;
}

// Whether `name` (a Host header's name part, IPv6 in brackets) is an IP address literal.
bool address_literal(const std::string& name) {
  in_addr v4{};
  in6_addr v6{};
  if (name.size() > 2 && name.front() == '[' && name.back() == ']') {
    return inet_pton(AF_INET6, name.substr(1, name.size() - 2).c_str(), &v6) == 1;
  }
  return inet_pton(AF_INET, name.c_str(), &v4) == 1;
}

// Compares without stopping at the first difference (the time taken says nothing of the token).
bool same_token(const std::string& given, const std::string& token) {
  unsigned char diff = given.size() == token.size() ? 0 : 1;
  for (std::size_t i = 0; i < given.size(); ++i) {
    diff |= static_cast<unsigned char>(given[i] ^ token[i % token.size()]);
  }
  return diff == 0;
}

// The token of a request: ?token=T, or an "Authorization: Bearer T" header.
std::string token_of(const httplib::Request& req) {
  if (req.has_param("token")) return req.get_param_value("token");
  const std::string auth = req.get_header_value("Authorization");
  const std::string scheme = "bearer ";
  if (auth.size() > scheme.size() && lower(auth.substr(0, scheme.size())) == scheme) {
    return auth.substr(scheme.size());
  }
  return "";
}

}  // namespace

std::vector<std::string> allowed_hosts(const HttpEndpoint& at) {
  std::vector<std::string> out = {host_key(at.host, at.port)};
  auto add = [&out](const std::string& key) {
    if (std::find(out.begin(), out.end(), key) == out.end()) out.push_back(key);
  };
  if (is_wildcard(at) || is_loopback(at)) {
    add(host_key("localhost", at.port));
    if (!is_wildcard(at)) {
      add(host_key("127.0.0.1", at.port));
      add(host_key("::1", at.port));
    }
  }
  if (!is_loopback(at)) {
    char name[256] = {};
    if (gethostname(name, sizeof name - 1) == 0 && name[0] != '\0') add(host_key(name, at.port));
  }
  return out;
}

bool host_allowed(const std::string& host_header, const HttpEndpoint& at,
                  const std::vector<std::string>& allowed) {
  const std::string h = normalised_host(host_header);
  if (h.empty()) return false;
  if (std::find(allowed.begin(), allowed.end(), h) != allowed.end()) return true;
  if (!is_wildcard(at)) return false;
  const auto colon = h.rfind(':');
  return h.substr(colon + 1) == std::to_string(at.port) && address_literal(h.substr(0, colon));
}

bool is_loopback(const HttpEndpoint& at) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(at.host.c_str(), nullptr, &hints, &found) != 0) return false;
  bool all = found != nullptr;
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    if (a->ai_family == AF_INET) {
      const auto* v4 = reinterpret_cast<const sockaddr_in*>(a->ai_addr);
      all = all && (ntohl(v4->sin_addr.s_addr) >> 24) == 127;
    } else if (a->ai_family == AF_INET6) {
      const auto* v6 = reinterpret_cast<const sockaddr_in6*>(a->ai_addr);
      all = all && IN6_IS_ADDR_LOOPBACK(&v6->sin6_addr);
    } else {
      all = false;
    }
  }
  freeaddrinfo(found);
  return all;
}

std::string read_http_token(const std::string& token_file) {
  std::string token;
  std::string from;
  if (!token_file.empty()) {
    std::ifstream in(token_file);
    if (!in) throw std::invalid_argument("cannot read the token file " + token_file);
    std::getline(in, token);
    from = "the token file " + token_file;
  } else if (const char* env = std::getenv("FLOCKMAP_HTTP_TOKEN"); env != nullptr && *env != 0) {
    token = env;
    from = "FLOCKMAP_HTTP_TOKEN";
  } else {
    return "";
  }
  const auto first = token.find_first_not_of(" \t\r");
  const auto last = token.find_last_not_of(" \t\r");
  token = first == std::string::npos ? "" : token.substr(first, last - first + 1);
  if (token.empty()) throw std::invalid_argument(from + " holds no token");
  for (const char c : token) {
    if (c < 0x21 || c > 0x7e) {
      throw std::invalid_argument(from + ": the token must be printable ASCII without blanks");
    }
  }
  return token;
}

HttpEndpoint parse_http_endpoint(const std::string& text) {
  const std::string expected = "expected ADDR:PORT, for instance 127.0.0.1:8080";
  HttpEndpoint at;
  std::string port;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') {
      throw std::invalid_argument("'" + text + "': " + expected + " or [::1]:8080");
    }
    at.host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos) throw std::invalid_argument("'" + text + "': " + expected);
    at.host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (at.host.find(':') != std::string::npos) {
      throw std::invalid_argument("'" + text + "': write an IPv6 address in brackets, [::1]:8080");
    }
  }
  if (at.host.empty()) throw std::invalid_argument("'" + text + "': no address; " + expected);
  for (char c : at.host) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '-' ||
                    c == ':' || c == '_' || c == '%';
    if (!ok) throw std::invalid_argument("'" + text + "': '" + at.host + "' is not an address");
  }
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("'" + text + "': the port must be a number from 1 to 65535");
  }
  at.port = std::stoi(port);
  if (at.port < 1 || at.port > 65535) {
    throw std::invalid_argument("'" + text + "': the port must be a number from 1 to 65535");
  }
  return at;
}

struct LiveView::Impl {
  Impl(const MonitorNode& node, const scenario::Scenario& s, const protocol::Schedule& schedule,
       const HttpEndpoint& where, Options o)
      : model(node, s, schedule),
        options(std::move(o)),
        at(where),
        hosts(allowed_hosts(where)),
        start(Clock::now()),
        last_build(start) {}

  void publish(Clock::time_point now) {
    const double seconds = std::chrono::duration<double>(now - start).count();
    auto text = std::make_shared<const std::string>(model.to_json(seconds).dump(
        -1, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
    {
      std::lock_guard<std::mutex> lock(mutex);
      latest = std::move(text);
      ++sequence;
    }
    changed.notify_all();
  }

  std::shared_ptr<const std::string> current() const {
    std::lock_guard<std::mutex> lock(mutex);
    return latest;
  }

  void routes();

  // The monitor's thread only.
  LiveSnapshot model;
  Options options;
  HttpEndpoint at;
  std::vector<std::string> hosts;  // the Host header values answered (allowed_hosts)
  Clock::time_point start, last_build;

  // Shared with the server's threads.
  mutable std::mutex mutex;
  std::condition_variable changed;
  std::shared_ptr<const std::string> latest;  // guarded by mutex
  std::uint64_t sequence = 0;                 // guarded by mutex; counts snapshots
  bool stopping = false;                      // guarded by mutex
  std::atomic<int> streams{0};

  // Last, so that they go first.
  httplib::Server server;
  std::atomic<bool> serving_done{false};
  std::thread thread;
};

void LiveView::Impl::routes() {
  // No Referer: the page's address may hold its token.
  server.set_default_headers({{"Cache-Control", "no-store"},
                              {"X-Content-Type-Options", "nosniff"},
                              {"Referrer-Policy", "no-referrer"}});
  server.set_payload_max_length(kMaxPayload);
  server.set_read_timeout(2);
  server.set_write_timeout(2);
  server.set_keep_alive_timeout(1);  // an idle connection delays the stop by at most this
  // cpp-httplib's default also sets SO_REUSEPORT, which would let a second server bind the
  // same port unnoticed: only SO_REUSEADDR (rebinding at once after a previous run).
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const auto threads = static_cast<std::size_t>(options.max_streams + kSpareThreads);
  // cpp-httplib takes ownership of the queue it gets here.
  server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };

  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    const bool get = req.method == "GET" || req.method == "HEAD";
    const auto length = req.get_header_value<std::uint64_t>("Content-Length");
    const bool too_many = req.headers.size() > kMaxHeaders;
    if (!get || length > kMaxPayload || too_many) {
      res.status = !get ? (known_path(req.path) ? 405 : 404) : too_many ? 431 : 413;
      if (res.status == 405) res.set_header("Allow", "GET, HEAD");
      res.set_header("Connection", "close");  // its body, if any, stays unread
      plain_error(res);
      return httplib::Server::HandlerResponse::Handled;
    }
    // Only the names it is bound to: a page of another site whose name was made to resolve
    // to this address (DNS rebinding) sends its own name, and gets nothing.
    const std::string host = req.get_header_value("Host");
    if (!host_allowed(host, at, hosts)) {
      res.status = 403;
      std::string names;
      for (const auto& h : hosts) names += (names.empty() ? "" : ", ") + h;
      plain_error(res, fmt::format("this live view answers only the Host names {} (got {})",
                                   names, host.empty() ? "none" : "'" + host + "'"));
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!options.token.empty() && !same_token(token_of(req), options.token)) {
      res.status = 401;
      res.set_header("WWW-Authenticate", "Bearer realm=\"flockmap live view\"");
      plain_error(res, fmt::format("{} token: open http://{}/?token=TOKEN with the token the "
                                   "monitor was given (--http-token-file or FLOCKMAP_HTTP_TOKEN)",
                                   token_of(req).empty() ? "this live view needs its" : "wrong",
                                   hosts.front()));
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) plain_error(res);
  });
  server.set_exception_handler(
      [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown exception";
        try {
          if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        spdlog::warn("live view: {} {}: {}", req.method, req.path, what);
        res.status = 500;
        plain_error(res);
      });

  server.Get("/", [](const httplib::Request&, httplib::Response& res) {
    // Everything the page needs is in it; forbid loading anything from elsewhere.
    res.set_header("Content-Security-Policy",
                   "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                   "img-src data:; connect-src 'self'; base-uri 'none'; form-action 'none'");
    res.set_content(std::string(live_page()), "text/html; charset=utf-8");
  });
  server.Get("/snapshot", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(*current(), "application/json");
  });
  server.Get("/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams.fetch_add(1) >= options.max_streams) {
      streams.fetch_sub(1);
      res.status = 503;
      res.set_header("Retry-After", "5");
      plain_error(res, "too many live views are open");
      return;
    }
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, sent = std::uint64_t{0}, first = true](std::size_t,
                                                      httplib::DataSink& sink) mutable {
          std::shared_ptr<const std::string> text;
          {
            std::unique_lock<std::mutex> lock(mutex);
            if (!first) {
              changed.wait_for(lock, kHeartbeat, [&] { return stopping || sequence != sent; });
            }
            if (stopping) {
              lock.unlock();
              sink.done();
              return true;
            }
            if (first || sequence != sent) {
              text = latest;
              sent = sequence;
            }
          }
          std::string chunk;
          if (first) chunk = "retry: 2000\n";  // reconnect after 2 s if the stream breaks
          first = false;
          chunk += text ? "data: " + *text + "\n\n" : std::string(": keep-alive\n\n");
          return sink.write(chunk.data(), chunk.size());
        },
        [this](bool /*success*/) { streams.fetch_sub(1); });
  });
}

LiveView::LiveView(const MonitorNode& node, const scenario::Scenario& s,
                   const protocol::Schedule& schedule, const HttpEndpoint& at)
    : LiveView(node, s, schedule, at, Options{}) {}

LiveView::LiveView(const MonitorNode& node, const scenario::Scenario& s,
                   const protocol::Schedule& schedule, const HttpEndpoint& at, Options options)
    : impl_(std::make_unique<Impl>(node, s, schedule, at, std::move(options))) {
  Impl& m = *impl_;
  m.publish(m.start);
  m.routes();
  if (!m.server.bind_to_port(at.host, at.port)) {
    throw ListenError(fmt::format("cannot listen on {}: {}", shown(at), bind_failure(at)));
  }
  m.thread = std::thread([&m] {
    m.server.listen_after_bind();
    m.serving_done = true;
  });
  // stop() only stops a server that runs: wait until it does.
  while (!m.server.is_running() && !m.serving_done)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (m.serving_done) {
    m.thread.join();
    throw ListenError(fmt::format("cannot listen on {}", shown(at)));
  }
  spdlog::info("live view at http://{}/{}", shown(at),
               m.options.token.empty() ? "" : " (open it with ?token=TOKEN)");
  if (!is_loopback(at)) {
    spdlog::warn("the live view listens on {}, not on loopback only: anyone who can reach it {}",
                 shown(at),
                 m.options.token.empty()
                     ? "can watch this run (give it a token: --http-token-file FILE or "
                       "FLOCKMAP_HTTP_TOKEN)"
                     : "and has the token can watch this run; the token travels unencrypted "
                       "(plain HTTP)");
  }
}

LiveView::~LiveView() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.stopping = true;
  }
  m.changed.notify_all();
  m.server.stop();
  if (m.thread.joinable()) m.thread.join();
}

void LiveView::on_step(const std::vector<protocol::Pose>& poses,
                       const protocol::LeaderState& leader, const SeriesRow& row) {
  Impl& m = *impl_;
  m.model.update(poses, leader, row);
  const auto now = Clock::now();
  if (!m.model.finished() && now - m.last_build < m.options.interval) return;
  m.last_build = now;
  m.publish(now);
}

std::string LiveView::snapshot() const { return *impl_->current(); }

}  // namespace flockmap::monitor
