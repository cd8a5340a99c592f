// The order-spec grammar (core/order_spec.h): MATLAB colon notation and lists, everything else
// refused before expansion.
#include "core/order_spec.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace snaprom {
namespace {

using V = std::vector<int>;

TEST(OrderSpec, MatlabColonNotationAndLists) {
  EXPECT_EQ(parseOrderSpec("14"), V({14}));
  EXPECT_EQ(parseOrderSpec("1:4"), V({1, 2, 3, 4}));
  EXPECT_EQ(parseOrderSpec("2:4:10"), V({2, 6, 10}));  // A:STEP:B as in MATLAB, not A:B:STEP
  EXPECT_EQ(parseOrderSpec("2:4:11"), V({2, 6, 10}));
  EXPECT_EQ(parseOrderSpec("1,5:7,20"), V({1, 5, 6, 7, 20}));
  EXPECT_EQ(parseOrderSpec(" 3 , 1 "), V({1, 3}));    // sorted, spaces around entries allowed
  EXPECT_EQ(parseOrderSpec("4,4,2:2:4"), V({2, 4}));  // duplicates removed
}

TEST(OrderSpec, RefusesEverythingElse) {
  for (const char* bad : {"", " ", "4abc", "2.5:4.9", "1,,2", "1,", ":3", "3:", "5:1", "1:0:5", "1:-1:5",
                          "1:2:3:4", "0", "-2", "0:3", "1e3", "abc", "99999999999", "1:1000000000"}) {
    EXPECT_THROW(parseOrderSpec(bad), OptionError) << "spec \"" << bad << "\"";
  }
}

TEST(OrderSpec, MessageNamesFieldSpecAndRule) {
  try {
    parseOrderSpec("1:1000000000", {"orders", 1, 100000, 10000});
    FAIL() << "no error";
  } catch (const OptionError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("orders"), std::string::npos) << m;
    EXPECT_NE(m.find("1:1000000000"), std::string::npos) << m;
    EXPECT_NE(m.find("<= 100000"), std::string::npos) << m;
  }
  OrderSpecOptions o;
  o.max_count = 3;
  EXPECT_EQ(parseOrderSpec("1:3", o), V({1, 2, 3}));
  EXPECT_THROW(parseOrderSpec("1:4", o), OptionError);  // counted before expansion
  o.field = "grid-sizes";
  o.min_value = 2;
  EXPECT_THROW(parseOrderSpec("1,4", o), OptionError);
}

}  // namespace
}  // namespace snaprom
