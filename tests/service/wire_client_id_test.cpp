// The one client id rule (wire/client_id.h), tested here once; the HTTP and DDS paths that apply
// it are tested against the real service (service_bad_requests_test, service_dds_test).
#include <gtest/gtest.h>

#include <string>

#include "io/json_field_error.h"
#include "wire/client_id.h"

namespace drcmpc::wire {
namespace {

TEST(ClientId, LettersDigitsAndTheFourSeparatorsUpTo200Characters) {
  EXPECT_TRUE(isValidClientId("robot-7"));
  EXPECT_TRUE(isValidClientId("http:127.0.0.1"));
  EXPECT_TRUE(isValidClientId("a_b.c:d-E9"));
  EXPECT_TRUE(isValidClientId(std::string(200, 'x')));
}

TEST(ClientId, EmptyTooLongOrAnyOtherCharacterIsRefused) {
  EXPECT_FALSE(isValidClientId(""));
  EXPECT_FALSE(isValidClientId(std::string(201, 'x')));
  for (const char* bad : {"a b", "a'b", "a\"b", "a/b", "a\nb", "caf\xc3\xa9", "a|b"})
    EXPECT_FALSE(isValidClientId(bad)) << bad;
  EXPECT_FALSE(isValidClientId(std::string("a\0b", 3)));
}

TEST(ClientId, CheckNamesTheFieldAndTheRule) {
  EXPECT_NO_THROW(checkClientId("robot-7"));
  try {
    checkClientId("a'b");
    FAIL() << "no exception";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.field(), "client_id");
    EXPECT_NE(std::string(e.what()).find("[A-Za-z0-9_.:-]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace drcmpc::wire
