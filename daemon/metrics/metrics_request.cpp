#include "daemon/metrics/metrics_request.hpp"

#include <limits>

#include <boost/asio/buffer.hpp>
#include <boost/beast/http/error.hpp>

namespace rimu::daemon::metrics {

namespace http = boost::beast::http;

RequestReader::RequestReader(std::size_t max_header_bytes) : max_header_bytes_(max_header_bytes) {
  parser_.header_limit(static_cast<std::uint32_t>(max_header_bytes));
  // Never read (buffer_body: no storage set up for it, and eager off: the parser stops after
  // the header): a body is no error of the request line and header that route it.
  parser_.body_limit(std::numeric_limits<std::uint64_t>::max());
  parser_.eager(false);
}

void RequestReader::decide(Route route) {
  decided_ = true;
  result_.route = route;
  pending_.clear();
  pending_.shrink_to_fit();
}

bool RequestReader::feed(std::string_view bytes) {
  if (decided_) return true;
  // The header goes to Beast once, whole: fed piecemeal, its parser's resumption skips checks
  // it makes on a whole buffer (a bare CR), so the same bytes in other chunks would be
  // decided differently (found by tests/fuzz/metrics_request_fuzz.cpp).
  const std::size_t from = pending_.size() < 3 ? 0 : pending_.size() - 3;
  pending_.append(bytes);
  const std::size_t end = pending_.find("\r\n\r\n", from);
  if (end == std::string::npos || end + 4 > max_header_bytes_) {
    if (pending_.size() > max_header_bytes_) decide(Route::header_too_large);
    return decided_;
  }
  boost::system::error_code ec;
  parser_.put(boost::asio::buffer(pending_.data(), end + 4), ec);
  if (ec == http::error::header_limit) {
    decide(Route::header_too_large);
    return true;
  }
  if (!parser_.is_header_done()) {
    decide(Route::bad_request);
    return true;
  }
  const http::request<http::buffer_body>& request = parser_.get();
  const std::string_view target(request.target().data(), request.target().size());
  const std::string_view path = target.substr(0, target.find('?'));
  if (path != "/metrics") {
    decide(Route::not_found);
  } else if (request.method() != http::verb::get) {
    decide(Route::method_not_allowed);
  } else {
    const auto accept = request.find(http::field::accept);
    result_.format = accept == request.end()
                         ? TextFormat::prometheus_0_0_4
                         : negotiate_format(std::string_view(accept->value().data(), accept->value().size()));
    decide(Route::metrics);
  }
  return true;
}

std::uint16_t status_code(Route route) {
  switch (route) {
    case Route::metrics: return 200;
    case Route::not_found: return 404;
    case Route::method_not_allowed: return 405;
    case Route::bad_request: return 400;
    case Route::header_too_large: return 431;
  }
  return 500;
}

namespace {
std::string_view reason_phrase(Route route) {
  switch (route) {
    case Route::metrics: return "OK";
    case Route::not_found: return "Not Found";
    case Route::method_not_allowed: return "Method Not Allowed";
    case Route::bad_request: return "Bad Request";
    case Route::header_too_large: return "Request Header Fields Too Large";
  }
  return "Internal Server Error";
}
}  // namespace

std::string_view refusal_body(Route route) {
  switch (route) {
    case Route::metrics: return "";
    case Route::not_found: return "rimud serves only /metrics\n";
    case Route::method_not_allowed: return "/metrics answers GET only\n";
    case Route::bad_request: return "not an HTTP/1.x request\n";
    case Route::header_too_large: return "request header too large\n";
  }
  return "";
}

std::string response_head(Route route, std::string_view content_type, std::size_t content_length) {
  std::string head = "HTTP/1.1 ";
  head += std::to_string(status_code(route));
  head += ' ';
  head += reason_phrase(route);
  head += "\r\nContent-Type: ";
  head += content_type;
  head += "\r\nContent-Length: ";
  head += std::to_string(content_length);
  if (route == Route::method_not_allowed) head += "\r\nAllow: GET";
  head += "\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n";
  return head;
}

}  // namespace rimu::daemon::metrics
