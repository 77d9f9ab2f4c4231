#include "core/natural_order.h"

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

TEST(NaturalLess, ComparesNumbersByValue) {
  EXPECT_TRUE(NaturalLess("img_9.png", "img_10.png"));
  EXPECT_FALSE(NaturalLess("img_10.png", "img_9.png"));
  EXPECT_TRUE(NaturalLess("img_009.png", "img_10.png"));
  EXPECT_TRUE(NaturalLess("a/img_2.png", "b/img_1.png"));
  EXPECT_FALSE(NaturalLess("img_1.png", "img_1.png"));
}

}  // namespace
}  // namespace uwsfm
