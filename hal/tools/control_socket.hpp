// The fault-injection control socket of tasc-simcart: a unix datagram socket; each
// datagram is one command (see SimulatedDriveSet::command), the answer is "ok" or
// "error: ...". Small helpers shared by tasc-simcart (server) and tasc-canopen-hil (client).
#pragma once

#include <string>

namespace tasc::hal::tools {

/// Binds a datagram socket at path (an existing file there is removed); throws.
int bind_datagram_socket(const std::string& path);
/// Sends one command to the server at server_path and waits up to timeout_ms for the
/// answer; returns "" on "ok", otherwise the error.
std::string send_command(const std::string& server_path, const std::string& command, int timeout_ms);

}  // namespace tasc::hal::tools
