#pragma once
// The console under test: its process and port, the pinned npm packages and scripts
// (js/, copied into the build tree beside their node_modules), a plain HTTP client and the
// console's resident memory.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "npm_packages.hpp"
#include "process.hpp"
#include "test_env.hpp"

namespace mimic::test {

struct ConsoleUnderTest {
  std::unique_ptr<Process> process;
  uint16_t port = 0;
  std::string token;  // printed by the console ("" = none)
  std::string scheme = "http";

  // Starts the console (port 0 unless given) and waits for its "serving" line.
  bool start(int domain, std::vector<std::string> extra = {}, const std::string& name = "console") {
    bool has_port = false;
    for (const auto& a : extra) has_port = has_port || a.rfind("port=", 0) == 0;
    if (!has_port) extra.insert(extra.end(), {"--set", "port=0"});
    process = std::make_unique<Process>(named_node_args(CONSOLE_EXE, name, domain, extra),
                                        std::vector<std::string>{}, true);
    if (!process->wait_for_line("console: serving", std::chrono::milliseconds(30000))) return false;
    std::smatch m;
    const std::string out = process->output();
    static const std::regex line(
        R"(console: serving (https?)://[^:]+:(\d+)/(\?token=([A-Za-z0-9._-]+))?)");
    if (!std::regex_search(out, m, line)) return false;
    scheme = m[1].str();
    port = static_cast<uint16_t>(std::stoi(m[2].str()));
    token = m[4].str();
    return port != 0;
  }
  std::string url(const std::string& path = "/") const {
    return scheme + "://127.0.0.1:" + std::to_string(port) + path +
           (token.empty() ? "" : "?token=" + token);
  }
  std::string ws_url() const {
    return std::string(scheme == "https" ? "wss" : "ws") + "://127.0.0.1:" + std::to_string(port) +
           "/ws" + (token.empty() ? "" : "?token=" + token);
  }
};

// `npm ci` of tests/console/js/package-lock.json into the build tree (once per lock).
inline std::string console_npm() { return npm_ci(CONSOLE_JS_DIR, NPM_EXE); }

// node <script> args... as a child process (stdout + stderr merged), run in the scripts' folder.
inline std::unique_ptr<Process> node_script(const std::string& script,
                                            const std::vector<std::string>& args) {
  std::vector<std::string> argv{NODE_EXE, std::string(CONSOLE_JS_DIR) + "/" + script};
  argv.insert(argv.end(), args.begin(), args.end());
  return std::make_unique<Process>(argv, std::vector<std::string>{}, true);
}

// The JSON lines a script printed.
inline std::vector<nlohmann::json> json_lines(const std::string& output) {
  std::vector<nlohmann::json> v;
  std::istringstream in(output);
  std::string l;
  while (std::getline(in, l)) {
    if (l.empty() || l[0] != '{') continue;
    auto j = nlohmann::json::parse(l, nullptr, false);
    if (!j.is_discarded()) v.push_back(j);
  }
  return v;
}

// The final {"ok": ...} line of a script, or null.
inline nlohmann::json final_line(const std::string& output) {
  nlohmann::json last;
  for (auto& j : json_lines(output))
    if (j.contains("ok")) last = j;
  return last;
}

struct HttpReply {
  int status = 0;  // 0: no reply
  std::string headers, body;
};

// One HTTP/1.1 request over a fresh TCP connection to 127.0.0.1:port.
inline HttpReply http_request(uint16_t port, const std::string& method, const std::string& target,
                              const std::vector<std::string>& headers = {}) {
  HttpReply r;
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return r;
  }
  std::string req = method + " " + target + " HTTP/1.1\r\n";
  bool connection = false, host = false;
  for (const auto& h : headers) {
    req += h + "\r\n";
    connection = connection || h.rfind("Connection:", 0) == 0;
    host = host || h.rfind("Host:", 0) == 0;
  }
  if (!host) req += "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  if (!connection) req += "Connection: close\r\n";
  req += "\r\n";
  (void)!write(fd, req.data(), req.size());
  std::string all;
  char buf[8192];
  ssize_t n;
  while ((n = read(fd, buf, sizeof buf)) > 0) {
    all.append(buf, static_cast<size_t>(n));
    // an upgrade (101) keeps the connection open: its headers are the whole reply
    if (all.rfind("HTTP/1.1 101", 0) == 0 && all.find("\r\n\r\n") != std::string::npos) break;
  }
  close(fd);
  if (all.rfind("HTTP/1.1 ", 0) != 0 || all.size() < 12) return r;
  r.status = std::stoi(all.substr(9, 3));
  const size_t end = all.find("\r\n\r\n");
  r.headers = all.substr(0, end);
  if (end != std::string::npos) r.body = all.substr(end + 4);
  return r;
}

// VmRSS of a process in kB (0 if unknown).
inline long rss_kb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string l;
  while (std::getline(f, l))
    if (l.rfind("VmRSS:", 0) == 0) return std::stol(l.substr(6));
  return 0;
}

}  // namespace mimic::test
