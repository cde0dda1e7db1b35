// docs/protocol.md is the contract: the values the server and rimuctl share through
// daemon/protocol/health_protocol.hpp must be the ones it names.
#include <gtest/gtest.h>

#include <cstddef>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#include "daemon/protocol/health_protocol.hpp"

namespace rimu::protocol {
namespace {

std::string protocol_document() {
  std::ifstream in(RIMU_PROTOCOL_DOC);
  EXPECT_TRUE(in) << "cannot read " << RIMU_PROTOCOL_DOC;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ProtocolDocument, NamesTheVersionTheSocketAndTheLimits) {
  const std::string doc = protocol_document();
  const std::string version = std::to_string(kProtoMajor) + "." + std::to_string(kProtoMinor);
  EXPECT_TRUE(contains(doc, "# rimud health socket protocol (proto " + version + ")"));
  EXPECT_TRUE(contains(
      doc, "\"proto_major\":" + std::to_string(kProtoMajor) + ",\"proto_minor\":" + std::to_string(kProtoMinor)));
  EXPECT_TRUE(contains(doc, std::string("`") + kDefaultSocketPath + "`"));
  EXPECT_TRUE(contains(doc, "| request line | " + std::to_string(kDefaultMaxRequestBytes) + " bytes"));
  EXPECT_EQ(kDefaultMaxPendingBytesPerClient, std::size_t{1} << 20);
  EXPECT_TRUE(contains(doc, "| output queue per client | 1 MiB"));
}

TEST(ProtocolDocument, DescribesEveryObjectClassAndRequestWord) {
  const std::string doc = protocol_document();
  for (const char* cls :
       {kClassVersion, kClassHealth, kClassStats, kClassConfig, kClassWatch, kClassReset, kClassError}) {
    EXPECT_TRUE(contains(doc, std::string("### ") + cls + "\n")) << cls;
  }
  for (const char* word :
       {kRequestVersion, kRequestHealth, kRequestWatch, kRequestStats, kRequestConfig, kRequestReset}) {
    EXPECT_TRUE(contains(doc, "| `" + request_line(word).substr(0, 1 + std::string(word).size()))) << word;
  }
}

}  // namespace
}  // namespace rimu::protocol
