#include <snake_can/can_bus.h>

#include <snake_can/frame_socket_bus.h>
#include <snake_can/socketcand.h>

#include <thread>

namespace snake_can {

void CanBus::writeBatch(const Frame* frames, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) write(frames[i]);
}

Frame CanBus::readOrThrow(std::chrono::nanoseconds timeout) {
  Frame f;
  const CanStatus s = read(f, timeout);
  if (s == CanStatus::kOk) return f;
  if (s == CanStatus::kTimeout) throw CanError(s, "no frame on " + uri() + " in time");
  throw CanError(s, decodeErrorFrame(f).describe() + " on " + uri());
}

CanUri parseCanUri(const std::string& uri) {
  const size_t sep = uri.find("://");
  if (sep == std::string::npos)
    throw CanError(CanStatus::kInvalidArgument,
                   "CAN bus URI '" + uri + "' has no scheme (socketcan://, sim://, socketcand://)");
  const std::string scheme = uri.substr(0, sep);
  const std::string rest = uri.substr(sep + 3);
  CanUri u;
  if (scheme == "socketcan") {
    if (rest.empty() || rest.find('/') != std::string::npos)
      throw CanError(CanStatus::kInvalidArgument, "socketcan URI '" + uri + "' must be socketcan://IFACE");
    u.scheme = CanUri::Scheme::kSocketCan;
    u.interface = rest;
    return u;
  }
  if (scheme == "sim") {
    if (rest.empty()) throw CanError(CanStatus::kInvalidArgument, "sim URI '" + uri + "' has no socket path");
    u.scheme = CanUri::Scheme::kSim;
    u.path = rest;
    return u;
  }
  if (scheme == "socketcand") {
    const size_t slash = rest.find('/');
    const size_t colon = rest.rfind(':', slash);
    if (slash == std::string::npos || colon == std::string::npos || colon == 0 || slash + 1 >= rest.size())
      throw CanError(CanStatus::kInvalidArgument,
                     "socketcand URI '" + uri + "' must be socketcand://HOST:PORT/CHANNEL");
    u.scheme = CanUri::Scheme::kSocketcand;
    u.host = rest.substr(0, colon);
    const std::string port = rest.substr(colon + 1, slash - colon - 1);
    size_t used = 0;
    long p = -1;
    try {
      p = std::stol(port, &used);
    } catch (const std::exception&) {
    }
    if (used != port.size() || p <= 0 || p > 65535)
      throw CanError(CanStatus::kInvalidArgument, "socketcand URI '" + uri + "' has a bad port '" + port + "'");
    u.port = static_cast<uint16_t>(p);
    u.channel = rest.substr(slash + 1);
    return u;
  }
  throw CanError(CanStatus::kInvalidArgument, "unknown CAN bus scheme '" + scheme + "' in '" + uri + "'");
}

std::unique_ptr<CanBus> openCanBus(const std::string& uri) {
  const CanUri u = parseCanUri(uri);
  switch (u.scheme) {
    case CanUri::Scheme::kSocketCan: return std::make_unique<SocketCanBus>(u.interface);
    case CanUri::Scheme::kSim: return std::make_unique<SimCanBus>(u.path);
    case CanUri::Scheme::kSocketcand: return std::make_unique<SocketcandBus>(u.host, u.port, u.channel, uri);
  }
  throw CanError(CanStatus::kInvalidArgument, uri);
}

std::unique_ptr<CanBus> openCanBusRetrying(const std::string& uri, const std::function<bool()>& keep_trying,
                                           const std::function<void(const CanError&)>& on_retry,
                                           std::chrono::nanoseconds retry_period) {
  while (keep_trying()) {
    try {
      return openCanBus(uri);
    } catch (const CanError& e) {
      if (e.status() == CanStatus::kInvalidArgument || e.status() == CanStatus::kUnsupported) throw;
      if (on_retry) on_retry(e);
    }
    std::this_thread::sleep_for(retry_period);
  }
  return nullptr;
}

}  // namespace snake_can
