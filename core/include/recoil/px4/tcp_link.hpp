// One TCP connection, served: `recoil sitl` listens, PX4 (the client) connects.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>

namespace recoil::px4 {

// What the link or its peer did wrong, as one line.
class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class TcpServer {
 public:
  // Listens on every interface; port 0 picks a free one. Throws LinkError
  // ("port N is in use") if it cannot.
  explicit TcpServer(uint16_t port);
  ~TcpServer();
  TcpServer(const TcpServer&) = delete;
  TcpServer& operator=(const TcpServer&) = delete;

  uint16_t port() const { return port_; }
  // Waits for the one client; throws LinkError after timeout_s.
  void accept_client(double timeout_s);
  // Throws LinkError if the peer has gone.
  void send(std::span<const uint8_t> bytes);
  // Waits up to timeout_s for bytes; returns how many (0: the peer closed the
  // connection). Throws LinkError on a timeout or a socket error.
  size_t receive(std::span<uint8_t> buffer, double timeout_s);

 private:
  int listen_fd_ = -1, client_fd_ = -1;
  uint16_t port_ = 0;
};

// Datagrams to one UDP port on this machine (PX4's MAVLink module: the
// warning for an onboard policy). A datagram nobody receives is not an error.
class UdpSender {
 public:
  explicit UdpSender(uint16_t port);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  void send(std::span<const uint8_t> bytes);

 private:
  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace recoil::px4
