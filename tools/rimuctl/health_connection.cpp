#include "tools/rimuctl/health_connection.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/write.hpp>

#include "daemon/protocol/health_protocol.hpp"

namespace rimu::rimuctl {
namespace {

// The longest line rimuctl accepts from the daemon: far above any HEALTH object, low enough
// that something that is not rimud cannot make rimuctl eat memory.
constexpr std::size_t kMaxReplyBytes = std::size_t{16} * 1024 * 1024;

std::string seconds_text(std::chrono::milliseconds t) {
  const auto ms = t.count();
  if (ms % 1000 == 0) return std::to_string(ms / 1000) + " s";
  return std::to_string(ms) + " ms";
}

}  // namespace

HealthConnection::HealthConnection(std::string socket_path, std::chrono::milliseconds timeout)
    : path_(std::move(socket_path)), timeout_(timeout), socket_(io_) {
  boost::system::error_code result = boost::asio::error::would_block;
  socket_.async_connect(boost::asio::local::stream_protocol::endpoint(path_),
                        [&result](const boost::system::error_code& ec) { result = ec; });
  io_.run_for(timeout_);
  if (result == boost::asio::error::would_block) {
    boost::system::error_code ignored;
    socket_.close(ignored);
    io_.restart();
    io_.run();
    throw ConnectionError("cannot connect to " + path_ + ": no answer within " + seconds_text(timeout_) +
                          " (rimud busy or stuck?)");
  }
  if (result) throw ConnectionError(describe_connect_failure(result));
  version_ = next_object(timeout_);
  const std::string greeting_class = text_field(version_, protocol::kClassKey, "");
  // Refused at the door (docs/protocol.md "Limits"): rimud says why instead of greeting.
  if (greeting_class == protocol::kClassError) {
    const std::string message = text_field(version_, "message", version_.dump());
    const bool too_many = text_field(version_, "reason", "") == protocol::kReasonTooManyClients;
    if (too_many && !message.starts_with("too many clients")) {
      throw DaemonError("rimud refused: too many clients (" + message + ")");
    }
    throw DaemonError("rimud refused: " + message);
  }
  if (greeting_class != protocol::kClassVersion) {
    throw ConnectionError(path_ + " did not greet with a VERSION object (is it rimud?): " + version_.dump());
  }
  int proto_major = 0;
  if (version_.contains("proto_major")) {
    const nlohmann::json& major = version_.at("proto_major");
    if (!major.is_number_integer()) {
      throw ConnectionError(path_ + " sent a VERSION object whose proto_major is " + major.dump() +
                            ", not a whole number (is it rimud?)");
    }
    proto_major = major.get<int>();
  }
  if (proto_major != protocol::kProtoMajor) {
    throw ConnectionError(path_ + " speaks protocol " + std::to_string(proto_major) + ", this rimuctl protocol " +
                          std::to_string(protocol::kProtoMajor));
  }
}

std::string HealthConnection::describe_connect_failure(const boost::system::error_code& ec) const {
  std::string text = "cannot connect to " + path_ + ": " + ec.message();
  switch (ec.value()) {
    case ENOENT: return text + " (is rimud running? is --socket right?)";
    case ECONNREFUSED: return text + " (the socket file exists but nothing listens: rimud is not running)";
    case EACCES:
    case EPERM: return text + " (ask for membership in the socket's group, e.g. rimud, or use sudo)";
    default: return text;
  }
}

void HealthConnection::send(std::string_view request_line) {
  std::string line(request_line);
  line += '\n';
  boost::system::error_code ec;
  boost::asio::write(socket_, boost::asio::buffer(line), ec);
  if (ec) throw ConnectionError("sending to rimud at " + path_ + " failed: " + ec.message());
}

nlohmann::json HealthConnection::next_object(std::optional<std::chrono::milliseconds> timeout) {
  std::optional<boost::system::error_code> result;
  std::size_t line_bytes = 0;
  boost::asio::async_read_until(socket_, boost::asio::dynamic_buffer(buffer_, kMaxReplyBytes), '\n',
                                [&](const boost::system::error_code& ec, std::size_t n) {
                                  result = ec;
                                  line_bytes = n;
                                });
  io_.restart();
  if (timeout) {
    io_.run_for(*timeout);
  } else {
    io_.run();
  }
  if (!result) {
    boost::system::error_code ignored;
    socket_.cancel(ignored);
    io_.restart();
    io_.run();
    throw ConnectionError("no reply from rimud at " + path_ + " within " + seconds_text(*timeout));
  }
  if (*result == boost::asio::error::eof) throw ConnectionClosed("rimud at " + path_ + " closed the connection");
  if (*result) throw ConnectionError("reading from rimud at " + path_ + " failed: " + result->message());
  const std::string line = buffer_.substr(0, line_bytes - 1);
  buffer_.erase(0, line_bytes);
  nlohmann::json object;
  try {
    object = nlohmann::json::parse(line);
  } catch (const nlohmann::json::parse_error& e) {
    throw ConnectionError("rimud at " + path_ + " sent a line that is not JSON (" + e.what() + ")");
  }
  if (!object.is_object()) {
    throw ConnectionError("rimud at " + path_ + " sent a line that is JSON but not an object: " + object.dump());
  }
  return object;
}

std::string HealthConnection::text_field(const nlohmann::json& object, const char* key, std::string fallback) const {
  if (!object.contains(key)) return fallback;
  const nlohmann::json& value = object.at(key);
  if (!value.is_string()) {
    throw ConnectionError("rimud at " + path_ + " sent an object whose '" + key + "' is " + value.dump() +
                          ", not a string: " + object.dump());
  }
  return value.get<std::string>();
}

nlohmann::json HealthConnection::request(std::string_view request_line, std::string_view expected_class) {
  send(request_line);
  while (true) {
    nlohmann::json reply = next_object(timeout_);
    const std::string cls = text_field(reply, protocol::kClassKey, "");
    if (cls == expected_class) return reply;
    if (cls == protocol::kClassError) throw DaemonError(text_field(reply, "message", reply.dump()));
    if (cls == protocol::kClassHealth) continue;  // pushed to a watcher, not our answer
    throw ConnectionError("rimud at " + path_ + " answered " + std::string(request_line) + " with class '" + cls +
                          "', expected " + std::string(expected_class));
  }
}

}  // namespace rimu::rimuctl
