// The TCP server of `recoil sitl` (recoil/px4/tcp_link.hpp): POSIX sockets.
#include "recoil/px4/tcp_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

namespace recoil::px4 {

namespace {

std::string os_error() { return std::strerror(errno); }

// Waits until fd is readable; false on a timeout.
bool wait_readable(int fd, double timeout_s) {
  pollfd p{fd, POLLIN, 0};
  for (;;) {
    const int n = ::poll(&p, 1, static_cast<int>(std::ceil(timeout_s * 1000.0)));
    if (n > 0) return true;
    if (n == 0) return false;
    if (errno != EINTR) throw LinkError("poll: " + os_error());
  }
}

}  // namespace

TcpServer::TcpServer(uint16_t port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw LinkError("socket: " + os_error());
  const int yes = 1;
  // Reuse a port in TIME_WAIT from an earlier run; a listening socket still refuses a second bind.
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_ANY);
  address.sin_port = htons(port);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw LinkError(error == EADDRINUSE ? "TCP port " + std::to_string(port) + " is in use (another simulator?); choose one with --port"
                                        : "cannot listen on TCP port " + std::to_string(port) + ": " + std::strerror(error));
  }
  if (::listen(listen_fd_, 1) != 0) throw LinkError("listen: " + os_error());
  socklen_t length = sizeof address;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&address), &length);
  port_ = ntohs(address.sin_port);
}

TcpServer::~TcpServer() {
  if (client_fd_ >= 0) ::close(client_fd_);
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void TcpServer::accept_client(double timeout_s) {
  if (!wait_readable(listen_fd_, timeout_s))
    throw LinkError("no simulator client connected to TCP port " + std::to_string(port_) + " within " +
                    std::to_string(static_cast<int>(timeout_s)) + " s");
  client_fd_ = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (client_fd_ < 0) throw LinkError("accept: " + os_error());
  const int yes = 1;
  // Lockstep sends small messages and waits for the answer: no Nagle delay.
  ::setsockopt(client_fd_, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
}

void TcpServer::send(std::span<const uint8_t> bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::send(client_fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EPIPE || errno == ECONNRESET) throw LinkError("the peer disconnected");
      throw LinkError("send: " + os_error());
    }
    bytes = bytes.subspan(static_cast<size_t>(n));
  }
}

size_t TcpServer::receive(std::span<uint8_t> buffer, double timeout_s) {
  if (!wait_readable(client_fd_, timeout_s))
    throw LinkError("the peer sent nothing for " + std::to_string(static_cast<int>(timeout_s)) + " s");
  for (;;) {
    const ssize_t n = ::recv(client_fd_, buffer.data(), buffer.size(), 0);
    if (n >= 0) return static_cast<size_t>(n);
    if (errno == EINTR) continue;
    if (errno == ECONNRESET) return 0;
    throw LinkError("recv: " + os_error());
  }
}

UdpSender::UdpSender(uint16_t port) : port_(port) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw LinkError("socket: " + os_error());
}

UdpSender::~UdpSender() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSender::send(std::span<const uint8_t> bytes) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(port_);
  // ECONNREFUSED from an earlier datagram only says nobody listened yet.
  if (::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) < 0 &&
      errno != ECONNREFUSED && errno != EINTR)
    throw LinkError("UDP port " + std::to_string(port_) + ": " + os_error());
}

}  // namespace recoil::px4
