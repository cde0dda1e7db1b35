#pragma once
// What a client of the metrics endpoint sent, decided as soon as its request header is in:
// GET /metrics is answered, anything else is refused with the status that says why. The
// bytes come in as the socket delivers them; the header is bounded (431 past it) and a body
// is never read (the connection closes after one response).
//
// Cannot throw on any input; cost linear in the bytes fed.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <boost/beast/http/buffer_body.hpp>
#include <boost/beast/http/parser.hpp>

#include "daemon/metrics/metrics_format.hpp"

namespace rimu::daemon::metrics {

inline constexpr std::size_t kDefaultMaxRequestHeaderBytes = 8192;

enum class Route : std::uint8_t {
  metrics,             // 200, the page
  not_found,           // 404: a path other than /metrics
  method_not_allowed,  // 405: /metrics with a method other than GET
  bad_request,         // 400: not an HTTP/1.x request
  header_too_large,    // 431: the header did not end within the bound
};

struct RoutedRequest {
  Route route = Route::bad_request;
  TextFormat format = TextFormat::prometheus_0_0_4;
};

class RequestReader {
 public:
  explicit RequestReader(std::size_t max_header_bytes = kDefaultMaxRequestHeaderBytes);

  // false while more bytes are needed; true once result() is decided (later bytes are ignored).
  bool feed(std::string_view bytes);
  bool decided() const { return decided_; }
  const RoutedRequest& result() const { return result_; }

 private:
  void decide(Route route);

  std::size_t max_header_bytes_;
  boost::beast::http::request_parser<boost::beast::http::buffer_body> parser_;
  std::string pending_;  // the header so far: Beast is given it once it is whole
  bool decided_ = false;
  RoutedRequest result_;
};

// The status line and headers of the answer to a request, and the body of a refusal.
std::uint16_t status_code(Route route);
std::string response_head(Route route, std::string_view content_type, std::size_t content_length);
std::string_view refusal_body(Route route);

}  // namespace rimu::daemon::metrics
