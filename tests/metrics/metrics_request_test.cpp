// The request reader (daemon/metrics/metrics_request.hpp): what each request is routed to,
// whatever way its bytes arrive, and the bound on the header.

#include <gtest/gtest.h>

#include <string>

#include "daemon/metrics/metrics_request.hpp"

namespace rimu::daemon::metrics {
namespace {

RoutedRequest read_whole(const std::string& bytes, std::size_t limit = kDefaultMaxRequestHeaderBytes) {
  RequestReader reader(limit);
  EXPECT_TRUE(reader.feed(bytes)) << bytes;
  return reader.result();
}

TEST(MetricsRequest, GetMetricsIsAnsweredInTheFormatAcceptAsksFor) {
  const RoutedRequest plain = read_whole("GET /metrics HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(plain.route, Route::metrics);
  EXPECT_EQ(plain.format, TextFormat::prometheus_0_0_4);
  // What Prometheus 2.42 sends.
  const RoutedRequest om = read_whole(
      "GET /metrics HTTP/1.1\r\nHost: x\r\nAccept: application/openmetrics-text;version=1.0.0,application/"
      "openmetrics-text;version=0.0.1;q=0.75,text/plain;version=0.0.4;q=0.5,*/*;q=0.1\r\n\r\n");
  EXPECT_EQ(om.route, Route::metrics);
  EXPECT_EQ(om.format, TextFormat::openmetrics);
  EXPECT_EQ(read_whole("GET /metrics?x=1 HTTP/1.0\r\n\r\n").route, Route::metrics);
}

TEST(MetricsRequest, OtherPathsAre404AndOtherMethods405) {
  EXPECT_EQ(read_whole("GET / HTTP/1.1\r\n\r\n").route, Route::not_found);
  EXPECT_EQ(read_whole("GET /metrics/ HTTP/1.1\r\n\r\n").route, Route::not_found);
  EXPECT_EQ(read_whole("GET /metricsx HTTP/1.1\r\n\r\n").route, Route::not_found);
  EXPECT_EQ(read_whole("POST /metrics HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc").route, Route::method_not_allowed);
  EXPECT_EQ(read_whole("POST /metrics HTTP/1.1\r\nContent-Length: 99999999999\r\n\r\n").route,
            Route::method_not_allowed);
  EXPECT_EQ(read_whole("HEAD /metrics HTTP/1.1\r\n\r\n").route, Route::method_not_allowed);
  EXPECT_EQ(read_whole("DELETE /x HTTP/1.1\r\n\r\n").route, Route::not_found);
  EXPECT_EQ(status_code(Route::method_not_allowed), 405);
  EXPECT_NE(response_head(Route::method_not_allowed, "text/plain", 0).find("\r\nAllow: GET\r\n"), std::string::npos);
}

TEST(MetricsRequest, GarbageIsABadRequest) {
  using namespace std::string_literals;
  EXPECT_EQ(read_whole("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\r\n\r\n"s).route, Route::bad_request);
  // A bare CR inside the header is refused however the bytes are split (tests/fuzz found a
  // split that Beast's resumed parse let through as unfinished).
  const std::string bare_cr = "GET /metrics HTTP/1.1\rHost: x\r\n\r\n";
  EXPECT_EQ(read_whole(bare_cr).route, Route::bad_request);
  RequestReader pieces;
  EXPECT_FALSE(pieces.feed(bare_cr.substr(0, 8)));
  EXPECT_FALSE(pieces.feed(bare_cr.substr(8, 20)));
  EXPECT_TRUE(pieces.feed(bare_cr.substr(28)));
  EXPECT_EQ(pieces.result().route, Route::bad_request);
  EXPECT_EQ(read_whole("GET /metrics SPDY/3\r\n\r\n").route, Route::bad_request);
  EXPECT_EQ(read_whole("GET /metrics HTTP/1.1\r\nNo colon here\r\n\r\n").route, Route::bad_request);
}

TEST(MetricsRequest, AHeaderPastTheBoundIs431EvenWithoutItsEnd) {
  RequestReader reader(256);
  EXPECT_FALSE(reader.feed("GET /metrics HTTP/1.1\r\n"));
  const std::string filler = "X-Filler: " + std::string(100, 'a') + "\r\n";
  bool decided = false;
  for (int i = 0; i < 4 && !decided; ++i) decided = reader.feed(filler);
  ASSERT_TRUE(decided);
  EXPECT_EQ(reader.result().route, Route::header_too_large);
  EXPECT_EQ(read_whole("GET /metrics HTTP/1.1\r\nX: " + std::string(300, 'b') + "\r\n\r\n", 256).route,
            Route::header_too_large);
}

TEST(MetricsRequest, ByteByByteIsTheSameAsAllAtOnce) {
  const std::string request =
      "GET /metrics HTTP/1.1\r\nHost: localhost\r\nAccept: application/openmetrics-text\r\n\r\n";
  RequestReader reader;
  for (std::size_t i = 0; i + 1 < request.size(); ++i) ASSERT_FALSE(reader.feed(request.substr(i, 1))) << i;
  ASSERT_TRUE(reader.feed(request.substr(request.size() - 1)));
  EXPECT_EQ(reader.result().route, Route::metrics);
  EXPECT_EQ(reader.result().format, TextFormat::openmetrics);
  // Later bytes (a pipelined second request) change nothing.
  EXPECT_TRUE(reader.feed("GET / HTTP/1.1\r\n\r\n"));
  EXPECT_EQ(reader.result().route, Route::metrics);
}

}  // namespace
}  // namespace rimu::daemon::metrics
