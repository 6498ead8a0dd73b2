#pragma once
// One accepted connection between its requests: its stream (with any bytes already received),
// the client address it counts against --client-connections, and how many requests it has had.
// While a request is handled, this_connection() is the connection of the calling HTTP thread.

#include <chrono>
#include <cstddef>
#include <string>

#include "socket_stream.h"

namespace grasp::server::detail {

struct ServedConnection {
  ServedConnection(int fd, std::chrono::milliseconds read_timeout,
                   std::chrono::milliseconds write_timeout)
      : stream(fd, read_timeout, write_timeout) {}

  SocketStream stream;
  bool counted = false;     ///< counts against its address's --client-connections
  bool over_limit = false;  ///< past --client-connections: one 429, then closed
  std::size_t requests = 0;
  std::chrono::steady_clock::time_point idle_since;  ///< its last answer, or its accept
};

/// The connection whose request the calling thread handles; null outside a request.
ServedConnection* this_connection();

}  // namespace grasp::server::detail
