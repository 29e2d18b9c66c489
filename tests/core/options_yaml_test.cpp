// Tests core/options_yaml.h: one field list per options struct reads, writes and checks YAML.
#include "core/options_yaml.h"

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace lidarad {
namespace {

enum class Colour { kRed, kGreen };
std::string to_string(Colour c) { return c == Colour::kRed ? "red" : "green"; }
void option_from_string(const std::string& s, Colour* out) {
  if (s == "red") *out = Colour::kRed;
  else if (s == "green") *out = Colour::kGreen;
  else throw std::invalid_argument("unknown colour '" + s + "' (expected red or green)");
}

struct Inner {
  double lr = 3e-4;
  int warmup = 10;
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("lr", o.lr);
    v("warmup", o.warmup);
  }
};

struct Outer {
  std::string name = "a";
  bool flag = false;
  int64_t count = 2;
  std::vector<int64_t> sizes = {64, 64};
  std::optional<double> target;  // unset = "auto"
  Colour colour = Colour::kRed;
  Inner inner;
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("name", o.name);
    v("flag", o.flag);
    v("count", o.count);
    v("sizes", o.sizes);
    v("target", o.target);
    v("colour", o.colour);
    v("inner", o.inner);
  }
  void validate() const {
    if (count < 0) throw std::invalid_argument("Outer: count must be >= 0");
  }
};

std::string message_of(const std::string& yaml) {
  try {
    options_from_yaml<Outer>(YAML::Load(yaml), "Outer");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(OptionsYaml, ReadsEveryKindOfFieldAndKeepsTheDefaultsOfAbsentKeys) {
  const auto o = options_from_yaml<Outer>(
      YAML::Load("name: b\nflag: true\nsizes: [8, 4, 2]\ntarget: -2.5\ncolour: green\ninner: {lr: 1.0e-3}\n"), "Outer");
  EXPECT_EQ(o.name, "b");
  EXPECT_TRUE(o.flag);
  EXPECT_EQ(o.count, 2);
  EXPECT_EQ(o.sizes, (std::vector<int64_t>{8, 4, 2}));
  ASSERT_TRUE(o.target.has_value());
  EXPECT_EQ(*o.target, -2.5);
  EXPECT_EQ(o.colour, Colour::kGreen);
  EXPECT_EQ(o.inner.lr, 1e-3);
  EXPECT_EQ(o.inner.warmup, 10);
  EXPECT_FALSE(options_from_yaml<Outer>(YAML::Load("target: auto"), "Outer").target.has_value());
  EXPECT_EQ(options_from_yaml<Outer>(YAML::Node(), "Outer").count, 2);  // null: the defaults
}

TEST(OptionsYaml, WritesWhatItReadsWithDoublesAsWritten) {
  Outer o;
  o.target = 0.1;
  const std::string text = options_to_yaml_string(o);
  EXPECT_NE(text.find("lr: 3.0e-4"), std::string::npos) << text;
  EXPECT_NE(text.find("target: 0.1"), std::string::npos) << text;
  EXPECT_NE(text.find("colour: red"), std::string::npos) << text;
  EXPECT_LT(text.find("name:"), text.find("inner:"));  // the field list's order
  const auto back = options_from_yaml<Outer>(YAML::Load(text), "Outer");
  EXPECT_EQ(options_to_yaml_string(back), text);
  EXPECT_NE(options_to_yaml_string(Outer{}).find("target: auto"), std::string::npos);
}

TEST(OptionsYaml, NamesThePathTheKeyAndWhatWasExpected) {
  const auto unknown = message_of("inner: {lrr: 1}\n");
  EXPECT_NE(unknown.find("Outer.inner: unknown key 'lrr'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("known keys: lr, warmup"), std::string::npos) << unknown;
  EXPECT_NE(message_of("count: many\n").find("Outer.count: expected an integer, got 'many'"), std::string::npos);
  EXPECT_NE(message_of("flag: maybe\n").find("Outer.flag: expected true or false"), std::string::npos);
  EXPECT_NE(message_of("inner: {lr: fast}\n").find("Outer.inner.lr: expected a number"), std::string::npos);
  EXPECT_NE(message_of("colour: blue\n").find("Outer.colour: unknown colour 'blue'"), std::string::npos);
  EXPECT_NE(message_of("inner: 3\n").find("Outer.inner: expected a YAML map"), std::string::npos);
  EXPECT_NE(message_of("[1, 2]\n").find("Outer: expected a YAML map"), std::string::npos);
  EXPECT_NE(message_of("count: -1\n").find("count must be >= 0"), std::string::npos);  // validate() runs
}

TEST(OptionsYaml, ListsTheKeysInOrder) {
  EXPECT_EQ(option_keys<Inner>(), (std::vector<std::string>{"lr", "warmup"}));
  EXPECT_TRUE(has_option_fields<Outer>);
  EXPECT_FALSE(has_option_fields<double>);
}

}  // namespace
}  // namespace lidarad
