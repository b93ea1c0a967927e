#include "firmware/watchdog.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

namespace vantage {
namespace {

// A stand-in for systemd's notification socket: a real AF_UNIX datagram socket that receives
// what sd_notify sends.
class NotifySocket {
 public:
  NotifySocket() {
    path_ = "/tmp/vantage_notify_" + std::to_string(::getpid());
    ::unlink(path_.c_str());
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path_.c_str());
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    timeval tv{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setenv("NOTIFY_SOCKET", path_.c_str(), 1);
    ::setenv("WATCHDOG_USEC", "5000000", 1);
    ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  }
  ~NotifySocket() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  std::string receive() {
    char buf[4096];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string path_;
  int fd_ = -1;
};

TEST(Watchdog, NotifiesReadyPetsWhileAliveAndStopsPettingWhenNot) {
  NotifySocket sock;
  Watchdog w;
  EXPECT_TRUE(w.enabled());
  EXPECT_EQ(w.intervalUs(), 5000000u);
  w.ready("exploring");
  EXPECT_EQ(sock.receive(), "READY=1\nSTATUS=exploring");
  w.tick(true, "t=1.0 s");
  EXPECT_EQ(sock.receive(), "WATCHDOG=1\nSTATUS=t=1.0 s");
  w.tick(false, "task 'mapping' is stuck in a run");
  EXPECT_EQ(sock.receive(), "STATUS=task 'mapping' is stuck in a run");  // no WATCHDOG=1
  EXPECT_EQ(w.petted(), 1);
  w.stopping("complete");
  EXPECT_EQ(sock.receive(), "STOPPING=1\nSTATUS=complete");
}

TEST(Watchdog, IsANoOpOutsideSystemd) {
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  Watchdog w;
  EXPECT_FALSE(w.enabled());
  w.ready("x");
  w.tick(true, "y");
  EXPECT_EQ(w.petted(), 1);
}

}  // namespace
}  // namespace vantage
