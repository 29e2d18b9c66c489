// Tests core/yaml_number.h: doubles print as the shortest text that reads back exactly.
#include "core/yaml_number.h"

#include <limits>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace lidarad {
namespace {

TEST(YamlNumber, PrintsDoublesAsWritten) {
  EXPECT_EQ(shortest_double(3e-4), "3.0e-4");
  EXPECT_EQ(shortest_double(0.1), "0.1");
  EXPECT_EQ(shortest_double(1.0 - 1.0 / 333.0), "0.996996996996997");
  EXPECT_EQ(shortest_double(4e-5), "4.0e-5");
  EXPECT_EQ(shortest_double(1e-20), "1.0e-20");
  EXPECT_EQ(shortest_double(2.5e10), "2.5e10");
  EXPECT_EQ(shortest_double(1e100), "1.0e100");
  EXPECT_EQ(shortest_double(1.0), "1.0");
  EXPECT_EQ(shortest_double(-5.0), "-5.0");
  EXPECT_EQ(shortest_double(std::numeric_limits<double>::infinity()), ".inf");
}

TEST(YamlNumber, ReadsBackBitForBit) {
  for (double v : {3e-4, 1.0 / 3.0, 1e-20, 123456.789, -2.5e10, 1.0 - 1.0 / 333.0, 0.0}) {
    const auto text = shortest_double(v);
    EXPECT_EQ(YAML::Load(text).as<double>(), v) << text;
  }
}

}  // namespace
}  // namespace lidarad
