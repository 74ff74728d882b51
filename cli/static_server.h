// A small blocking HTTP/1.0 server of one folder's files on 127.0.0.1 (`genu view --serve`):
// GET and HEAD of files under the folder, one connection at a time, until interrupted.
#pragma once

#include <string>

namespace genu::cli {

// Binds 127.0.0.1:port (0: a free port), calls on_ready(actual port), then serves `folder`
// until SIGINT/SIGTERM. Throws std::runtime_error when the port cannot be bound.
void ServeFolder(const std::string& folder, int port, void (*on_ready)(int port));

}  // namespace genu::cli
