#include "cli/static_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace genu::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

std::string ContentType(const std::filesystem::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".json") return "application/json";
  return "application/octet-stream";
}

void SendAll(int fd, const std::string& s) {
  size_t sent = 0;
  while (sent < s.size()) {
    const ssize_t k = send(fd, s.data() + sent, s.size() - sent, MSG_NOSIGNAL);
    if (k <= 0) return;  // the client went away
    sent += static_cast<size_t>(k);
  }
}

// Answers one request on fd: the file under root named by the request's path.
void Answer(int fd, const std::filesystem::path& root) {
  std::string request;
  char buf[4096];
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 65536) {
    const ssize_t k = recv(fd, buf, sizeof buf, 0);
    if (k <= 0) break;
    request.append(buf, static_cast<size_t>(k));
  }
  std::istringstream line(request.substr(0, request.find("\r\n")));
  std::string method, target;
  line >> method >> target;
  auto reply = [&](const std::string& status, const std::string& type, const std::string& body) {
    std::ostringstream head;
    head << "HTTP/1.0 " << status << "\r\nContent-Type: " << type
         << "\r\nContent-Length: " << body.size() << "\r\nCache-Control: no-store\r\n\r\n";
    SendAll(fd, head.str() + (method == "HEAD" ? "" : body));
  };
  if (method != "GET" && method != "HEAD") {
    reply("405 Method Not Allowed", "text/plain", "only GET and HEAD\n");
    return;
  }
  std::string path = target.substr(0, target.find_first_of("?#"));
  if (path.empty() || path.back() == '/') path += "index.html";
  // Only plain names below the folder: no "..", no absolute escapes.
  const std::filesystem::path rel = std::filesystem::path(path).relative_path().lexically_normal();
  if (rel.empty() || rel.begin()->string() == "..") {
    reply("403 Forbidden", "text/plain", "outside the served folder\n");
    return;
  }
  std::ifstream in(root / rel, std::ios::binary);
  if (!in || std::filesystem::is_directory(root / rel)) {
    reply("404 Not Found", "text/plain", path + ": no such file\n");
    return;
  }
  std::ostringstream body;
  body << in.rdbuf();
  reply("200 OK", ContentType(rel), body.str());
}

}  // namespace

void ServeFolder(const std::string& folder, int port, void (*on_ready)(int port)) {
  const int server = socket(AF_INET, SOCK_STREAM, 0);
  if (server < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  const int yes = 1;
  setsockopt(server, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      listen(server, 16) != 0) {
    const std::string why = std::strerror(errno);
    close(server);
    throw std::runtime_error("--port " + std::to_string(port) + ": cannot listen on 127.0.0.1:" +
                             std::to_string(port) + " (" + why + ")");
  }
  socklen_t len = sizeof addr;
  getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
  // No SA_RESTART: a signal interrupts accept() so the loop sees g_stop.
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  on_ready(ntohs(addr.sin_port));
  const std::filesystem::path root(folder);
  while (!g_stop) {
    const int client = accept(server, nullptr, nullptr);
    if (client < 0) continue;  // interrupted, or a client that gave up
    Answer(client, root);
    close(client);
  }
  close(server);
}

}  // namespace genu::cli
