#include "control_socket.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace tasc::hal::tools {

namespace {
sockaddr_un address(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path) throw std::invalid_argument("control socket path too long: " + path);
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  return a;
}
}  // namespace

int bind_datagram_socket(const std::string& path) {
  const sockaddr_un a = address(path);
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "control socket");
  ::unlink(path.c_str());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) < 0) {
    const int e = errno;
    ::close(fd);
    throw std::system_error(e, std::generic_category(), "control socket: bind " + path);
  }
  return fd;
}

std::string send_command(const std::string& server_path, const std::string& command, int timeout_ms) {
  const std::string own = server_path + ".client." + std::to_string(::getpid());
  int fd = -1;
  try {
    fd = bind_datagram_socket(own);
  } catch (const std::exception& e) {
    return e.what();
  }
  const sockaddr_un to = address(server_path);
  std::string result;
  if (::sendto(fd, command.data(), command.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) <
      0) {
    result = "cannot send to " + server_path + ": " + std::strerror(errno) + " (is tasc-simcart running?)";
  } else {
    pollfd p{fd, POLLIN, 0};
    char buf[512];
    if (::poll(&p, 1, timeout_ms) <= 0) {
      result = "no answer from " + server_path + " within " + std::to_string(timeout_ms) + " ms";
    } else {
      const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
      buf[n > 0 ? n : 0] = 0;
      result = std::strcmp(buf, "ok") == 0 ? "" : std::string(buf);
    }
  }
  ::close(fd);
  ::unlink(own.c_str());
  return result;
}

}  // namespace tasc::hal::tools
