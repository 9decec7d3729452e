#pragma once
// HTTP/1.1 over a bare loopback socket, for tests that must send what a well-behaved client
// never would (partial headers, endless chunked bodies, raw paths) and time the answers.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>

namespace gs::server::testing {

// A connected loopback socket (-1 on failure); blocking unless `nonblocking`.
inline int connectLoopback(int port, bool nonblocking = false) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | (nonblocking ? SOCK_NONBLOCK : 0), 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 &&
      !(nonblocking && errno == EINPROGRESS)) {
    ::close(fd);
    return -1;
  }
  return fd;
}

inline bool sendAll(int fd, const std::string& data) {
  size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::send(fd, data.data() + off, data.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return false;
    off += static_cast<size_t>(n);
  }
  return true;
}

struct RawResponse {
  int status = 0;  // 0: no complete status line before the deadline or the close
  std::string head;
  std::string body;
  bool closed = false;  // the server closed the connection
  std::chrono::microseconds elapsed{0};

  std::string header(const std::string& name) const {
    std::string lower_head, lower_name;
    for (char c : head)
      lower_head += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (char c : name)
      lower_name += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const auto p = lower_head.find("\r\n" + lower_name + ":");
    if (p == std::string::npos) return "";
    const auto start = head.find_first_not_of(' ', p + 3 + name.size());
    return head.substr(start, head.find("\r\n", start) - start);
  }
};

// Reads one response (Content-Length bodies, or up to `max_body` bytes otherwise, or to
// the close) until `timeout` has passed since `t0`.
// `carry` (optional) keeps the bytes read past this response (pipelined responses) and
// supplies the ones a previous call kept.
inline RawResponse readResponse(int fd, std::chrono::steady_clock::time_point t0,
                                std::chrono::milliseconds timeout, size_t max_body = 1 << 20,
                                std::string* carry = nullptr) {
  RawResponse r;
  std::string buf = carry ? std::move(*carry) : std::string();
  if (carry) carry->clear();
  const auto deadline = t0 + timeout;
  size_t want = std::string::npos;
  for (bool first = true;; first = false) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) break;
    if (first && !buf.empty()) {
      // Parse what was carried over before reading more.
      const auto end = buf.find("\r\n\r\n");
      if (end != std::string::npos) {
        r.head = buf.substr(0, end + 2);
        buf.erase(0, end + 4);
        if (r.head.rfind("HTTP/1.", 0) == 0 && r.head.size() > 12) {
          r.status = std::atoi(r.head.c_str() + 9);
        }
        const std::string cl = r.header("Content-Length");
        want = cl.empty() ? max_body : std::stoul(cl);
        if (buf.size() >= want) break;
      }
    }
    pollfd p{fd, POLLIN, 0};
    const int ms = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count());
    if (::poll(&p, 1, std::max(1, ms)) <= 0) continue;
    char tmp[16384];
    const ssize_t n = ::recv(fd, tmp, sizeof tmp, 0);
    if (n <= 0) {
      r.closed = true;
      break;
    }
    buf.append(tmp, static_cast<size_t>(n));
    if (r.head.empty()) {
      const auto end = buf.find("\r\n\r\n");
      if (end == std::string::npos) continue;
      r.head = buf.substr(0, end + 2);
      buf.erase(0, end + 4);
      if (r.head.rfind("HTTP/1.", 0) == 0 && r.head.size() > 12) {
        r.status = std::atoi(r.head.c_str() + 9);
      }
      const std::string cl = r.header("Content-Length");
      want = cl.empty() ? max_body : std::stoul(cl);
    }
    if (!r.head.empty() && buf.size() >= want) break;
  }
  r.body = buf;
  if (!r.head.empty() && want != std::string::npos && r.body.size() > want) {
    if (carry) *carry = r.body.substr(want);
    r.body.resize(want);
  }
  r.elapsed =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);
  if (r.status == 0) r.head.clear();
  return r;
}

// One request on a fresh connection, timed from connect to the end of the answer.
inline RawResponse rawRequest(int port, const std::string& request,
                              std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto t0 = std::chrono::steady_clock::now();
  const int fd = connectLoopback(port);
  if (fd < 0) return {};
  RawResponse r;
  if (sendAll(fd, request)) r = readResponse(fd, t0, timeout);
  ::close(fd);
  return r;
}

inline RawResponse rawGet(int port, const std::string& path,
                          std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  return rawRequest(
      port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n", timeout);
}

}  // namespace gs::server::testing
