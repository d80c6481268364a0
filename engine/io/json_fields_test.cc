#include "io/json_fields.h"

#include <gtest/gtest.h>

#include "testing.h"

namespace semap {
namespace {

struct Inner {
  double margin = std::numeric_limits<double>::infinity();
  std::vector<int> depths = {13, 14};
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("margin", self.margin);
    v("depths", self.depths);
  }
};

struct Outer {
  enum class Mode { kFast, kExact };
  static constexpr json::Names kModeNames{
      std::to_array<json::Named<Mode>>({{Mode::kFast, "fast"}, {Mode::kExact, "exact"}})};
  int count = 3;
  std::uint8_t small = 7;
  bool on = true;
  std::string name = "road13";
  Mode mode = Mode::kFast;
  Inner inner;
  std::vector<Inner> layers = {Inner{}, Inner{1.5, {}}};
  std::optional<std::filesystem::path> file;
  template <class Self, class Visitor>
  static void Fields(Self& self, Visitor& v) {
    v("count", self.count);
    v("small", self.small);
    v("on", self.on);
    v("name", self.name);
    v("mode", self.mode, kModeNames);
    v("inner", self.inner);
    v("layers", self.layers);
    v("file", self.file);
  }
};

TEST(JsonFields, WritesEveryFieldAndReadsItBack) {
  Outer o;
  o.count = -4;
  o.mode = Outer::Mode::kExact;
  o.inner.depths = {1, 2, 3};
  o.file = "/tmp/x";
  const nlohmann::json j = json::Write(o);
  EXPECT_EQ(j["mode"], "exact");
  EXPECT_EQ(j["inner"]["margin"], "inf");  // JSON has no infinity
  EXPECT_TRUE(j.contains("file"));
  const Outer back = json::Read<Outer>(j, "test");
  EXPECT_EQ(json::Write(back), j);
  EXPECT_TRUE(std::isinf(back.inner.margin));
  EXPECT_EQ(back.layers[1].margin, 1.5);
  // Missing keys keep the defaults.
  const Outer partial = json::Read<Outer>({{"count", 9}}, "test");
  EXPECT_EQ(partial.count, 9);
  EXPECT_EQ(partial.name, "road13");
}

TEST(JsonFields, RefusesUnknownKeysAndMistypedValuesNamingThem) {
  using testing::ErrorOf;
  const auto error = [](const nlohmann::json& j) {
    return ErrorOf([&] { json::Read<Outer>(j, "manifest.json: config"); });
  };
  EXPECT_NE(error({{"cuont", 1}}).find("manifest.json: config.cuont: unknown key"),
            std::string::npos);
  EXPECT_NE(error({{"inner", {{"margni", 1}}}}).find("config.inner.margni: unknown key"),
            std::string::npos);
  EXPECT_NE(error({{"count", "3"}}).find("config.count: expected a whole number, got a string"),
            std::string::npos);
  EXPECT_NE(error({{"count", 2.5}}).find("config.count: expected a whole number"),
            std::string::npos);
  EXPECT_NE(error({{"small", 300}}).find("config.small: 300 is out of range"), std::string::npos);
  EXPECT_NE(error({{"on", 1}}).find("config.on: expected true or false"), std::string::npos);
  EXPECT_NE(error({{"mode", "slow"}}).find("config.mode: \"slow\" is not one of fast | exact"),
            std::string::npos);
  EXPECT_NE(error({{"layers", {{{"depths", {1, "x"}}}}}}).find("config.layers[0].depths[1]"),
            std::string::npos);
  EXPECT_NE(error(nlohmann::json::array()).find("expected an object, got an array"),
            std::string::npos);
  EXPECT_NE(error({{"inner", {{"margin", "lots"}}}}).find("expected a number, got \"lots\""),
            std::string::npos);
}

}  // namespace
}  // namespace semap
