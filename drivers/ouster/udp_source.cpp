// Linux UDP receive path: poll → recvmmsg(MSG_DONTWAIT) in batches, SO_TIMESTAMPNS per datagram.
#include "drivers/ouster/udp_source.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "scheduler/clock.h"

namespace vantage::ouster {

namespace {

constexpr std::size_t kMaxDatagram = 65536;

std::uint32_t resolveIpv4(const std::string& host) {
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) == 1) return a.s_addr;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res)
    throw std::runtime_error("udp: cannot resolve '" + host + "' to IPv4");
  const std::uint32_t v = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr.s_addr;
  freeaddrinfo(res);
  return v;
}

}  // namespace

UdpSource::UdpSource(const UdpSourceConfig& cfg, std::size_t lidar_size)
    : cfg_(cfg), lidar_size_(lidar_size) {
  if (cfg_.batch < 1) cfg_.batch = 1;
  lidar_fd_ = openSocket(cfg_.lidar_port, lidar_port_);
  if (cfg_.imu_port >= 0) {
    try {
      imu_fd_ = openSocket(cfg_.imu_port, imu_port_);
    } catch (...) {
      ::close(lidar_fd_);
      throw;
    }
  }
  buffers_.assign(static_cast<std::size_t>(cfg_.batch), std::vector<std::uint8_t>(kMaxDatagram));
}

UdpSource::~UdpSource() {
  if (lidar_fd_ >= 0) ::close(lidar_fd_);
  if (imu_fd_ >= 0) ::close(imu_fd_);
}

int UdpSource::openSocket(int port, int& bound_port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("udp: socket: ") + std::strerror(errno));
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  // Ask for the buffer; the kernel caps it at net.core.rmem_max (and reports double).
  int want = cfg_.receive_buffer_bytes;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &want, sizeof(want));
  int got = 0;
  socklen_t gl = sizeof(got);
  getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &got, &gl);
  rcvbuf_granted_ = rcvbuf_granted_ == 0 ? got : std::min(rcvbuf_granted_, got);
  setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof(one));

  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, cfg_.bind_address.c_str(), &addr.sin_addr) != 1) {
    ::close(fd);
    throw std::runtime_error("udp: bad bind address '" + cfg_.bind_address + "'");
  }
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("udp: bind " + cfg_.bind_address + ":" + std::to_string(port) + ": " +
                             err);
  }
  socklen_t al = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &al);
  bound_port = ntohs(addr.sin_port);
  return fd;
}

void UdpSource::receiveBatch(int fd, PacketKind kind, std::uint16_t port) {
  const std::size_t n = buffers_.size();
  std::vector<mmsghdr> msgs(n);
  std::vector<iovec> iov(n);
  std::vector<std::array<char, CMSG_SPACE(sizeof(timespec))>> ctrl(n);
  for (std::size_t i = 0; i < n; ++i) {
    iov[i] = {buffers_[i].data(), buffers_[i].size()};
    msgs[i] = {};
    msgs[i].msg_hdr.msg_iov = &iov[i];
    msgs[i].msg_hdr.msg_iovlen = 1;
    msgs[i].msg_hdr.msg_control = ctrl[i].data();
    msgs[i].msg_hdr.msg_controllen = ctrl[i].size();
  }
  const int got = recvmmsg(fd, msgs.data(), static_cast<unsigned>(n), MSG_DONTWAIT, nullptr);
  if (got < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++counters_.errors;
    return;
  }
  if (got == 0) return;
  ++counters_.batches;
  // One realtime→monotonic offset per batch: the stamps are microseconds apart.
  const TimeNs mono = sched::clockNs(CLOCK_MONOTONIC);
  const TimeNs real = sched::clockNs(CLOCK_REALTIME);
  for (int i = 0; i < got; ++i) {
    ++counters_.datagrams;
    const msghdr& h = msgs[i].msg_hdr;
    if (h.msg_flags & MSG_TRUNC) {
      ++counters_.truncated;
      continue;
    }
    RawPacket p;
    p.dst_port = port;
    p.bytes.assign(buffers_[i].begin(), buffers_[i].begin() + msgs[i].msg_len);
    p.receive_time_ns = mono;
    for (cmsghdr* c = CMSG_FIRSTHDR(&h); c; c = CMSG_NXTHDR(const_cast<msghdr*>(&h), c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
        timespec ts;
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        p.receive_time_ns = static_cast<TimeNs>(ts.tv_sec) * kNsPerSec + ts.tv_nsec - real + mono;
      }
    }
    p.kind = kind;
    queue_.push_back(std::move(p));
  }
}

ReadResult UdpSource::read(RawPacket& out, int timeout_ms) {
  if (queue_.empty()) {
    pollfd fds[2];
    int nfds = 0;
    fds[nfds++] = {lidar_fd_, POLLIN, 0};
    if (imu_fd_ >= 0) fds[nfds++] = {imu_fd_, POLLIN, 0};
    const int r = ::poll(fds, static_cast<nfds_t>(nfds), timeout_ms);
    if (r <= 0) return ReadResult::Timeout;
    if (fds[0].revents & POLLIN)
      receiveBatch(lidar_fd_, PacketKind::Lidar, static_cast<std::uint16_t>(lidar_port_));
    if (nfds > 1 && (fds[1].revents & POLLIN))
      receiveBatch(imu_fd_, PacketKind::Imu, static_cast<std::uint16_t>(imu_port_));
    if (queue_.empty()) return ReadResult::Timeout;
  }
  out = std::move(queue_.front());
  queue_.pop_front();
  return ReadResult::Packet;
}

std::string UdpSource::describe() const {
  std::string s = "udp:" + cfg_.bind_address + ":" + std::to_string(lidar_port_);
  if (imu_port_ >= 0) s += "+" + std::to_string(imu_port_);
  return s;
}

UdpSender::UdpSender(const std::string& host, int port) : port_(port) {
  addr_be_ = resolveIpv4(host);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("udp: socket: ") + std::strerror(errno));
  int buf = 4 << 20;
  setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &buf, sizeof(buf));
}

UdpSender::~UdpSender() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpSender::send(const std::uint8_t* data, std::size_t size, int port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port != 0 ? port : port_));
  addr.sin_addr.s_addr = addr_be_;
  const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  return n == static_cast<ssize_t>(size);
}

}  // namespace vantage::ouster
