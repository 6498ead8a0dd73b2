#pragma once
// One accepted connection between its requests: its stream (with any bytes already received),
// the client address it counts against --client-connections, and how many requests it has had.
// While a request is handled, this_connection() is the connection of the calling HTTP thread.
// A connection the watchdog watches leaves it as it is destroyed, before its descriptor closes.

#include <chrono>
#include <cstddef>
#include <string>

#include "socket_stream.h"

namespace grasp::server::detail {

class ConnectionWatchdog;

struct ServedConnection {
  ServedConnection(int fd, std::chrono::milliseconds read_timeout,
                   std::chrono::milliseconds write_timeout)
      : stream(fd, read_timeout, write_timeout) {}
  ~ServedConnection();  ///< leaves the watchdog, then the stream closes the descriptor
  ServedConnection(const ServedConnection&) = delete;
  ServedConnection& operator=(const ServedConnection&) = delete;

  /// Watches this connection from now on (FairServer, as a thread first takes it).
  void watch(ConnectionWatchdog& w);

  SocketStream stream;
  bool counted = false;     ///< counts against its address's --client-connections
  bool over_limit = false;  ///< past --client-connections: one 429, then closed
  std::size_t requests = 0;
  std::chrono::steady_clock::time_point idle_since;  ///< its last answer, or its accept
  ConnectionWatchdog* watchdog = nullptr;            ///< the one watching it, if any
};

/// The connection whose request the calling thread handles; null outside a request.
ServedConnection* this_connection();

}  // namespace grasp::server::detail
