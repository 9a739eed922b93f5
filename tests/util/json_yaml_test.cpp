// lgl/util/json and yaml: a key given twice (and, in YAML, a key that is no name) is an error naming the file,
// the key's path and (YAML) its line; the same key in sibling or nested objects is not a repeat.
#include <cstdint>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "lgl/util/error.hpp"
#include "lgl/util/json.hpp"
#include "lgl/util/yaml.hpp"

namespace {

// The InputError message of parse(text, source), "" if it parses.
template <class Parse>
std::string error_of(Parse parse, const std::string& text, const char* source) {
  try {
    (void)parse(text, source);
  } catch (const lgl::InputError& e) {
    return e.what();
  }
  return "";
}

std::string json_error(const std::string& text) { return error_of(lgl::parse_json, text, "in.json"); }
std::string yaml_error(const std::string& text) { return error_of(lgl::parse_yaml, text, "in.yaml"); }

// The InputError message of f(), "" if it returns.
template <class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const lgl::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ParseJson, ARepeatedKeyIsNamedByItsPath) {
  EXPECT_EQ(json_error(R"({"horizon": 8, "lanes": 3, "horizon": 12})"), "in.json: horizon: duplicate key");
  EXPECT_EQ(json_error(R"({"weights": {"w1": 1, "w2": 2, "w1": 3}})"), "in.json: weights.w1: duplicate key");
  EXPECT_EQ(json_error(R"({"cars": [{"id": "ego", "v": 1}, {"id": "a", "v": 2, "v": 3}]})"),
            "in.json: cars[1].v: duplicate key");
  // indices count every element kind: scalars, arrays and objects before the one with the repeat
  EXPECT_EQ(json_error(R"({"s": {"d": [[1, 2], 7, {"x": 1}, [3, {"x": 1, "x": 2}]]}})"),
            "in.json: s.d[3][1].x: duplicate key");
  EXPECT_EQ(json_error(R"([{"a": 1}, {"b": {"c": 1, "c": 1}}])"), "in.json: [1].b.c: duplicate key");
}

TEST(ParseJson, EqualKeysInDifferentObjectsAreNoRepeat) {
  const nlohmann::json j = lgl::parse_json(R"({"a": {"a": 1, "b": [{"a": 2}, {"a": 3}]}, "b": {"a": 4}})", "in.json");
  EXPECT_EQ(j["a"]["a"], 1);
  EXPECT_EQ(j["a"]["b"][1]["a"], 3);
  EXPECT_EQ(j["b"]["a"], 4);
  // after an object closes, its parent goes on with its own keys
  EXPECT_EQ(lgl::parse_json(R"({"x": {"y": 1}, "y": 2})", "in.json")["y"], 2);
}

TEST(ParseJson, SyntaxErrorsNameTheSource) {
  EXPECT_EQ(json_error(R"({"a": 1,})").rfind("in.json: bad JSON: ", 0), 0u);
  EXPECT_EQ(json_error("1e999").rfind("in.json: bad JSON: ", 0), 0u);  // too large for a double
  // ... and where it is (review 32: nlohmann's message names no place)
  EXPECT_EQ(json_error(R"({"a": {"b": [[1], [2, 1e999]]}})").rfind("in.json: bad JSON at a.b[1][1]: ", 0), 0u);
  EXPECT_NE(json_error("").find("in.json: bad JSON"), std::string::npos);
}

TEST(ParseYaml, ARepeatedKeyIsNamedWithItsLine) {
  EXPECT_EQ(yaml_error("duration: 40  # [s]\ndensity: 1\nduration: 50\n"), "in.yaml:3:1: duration: duplicate key");
  EXPECT_EQ(yaml_error("sim:\n  lanes: 4\n  lanes: 3\n"), "in.yaml:3:3: sim.lanes: duplicate key");
  EXPECT_EQ(yaml_error("runs:\n  - {a: 1}\n  - {a: 1, a: 2}\n"), "in.yaml:3:12: runs[1].a: duplicate key");
}

TEST(ParseYaml, EqualKeysInDifferentMappingsAreNoRepeat) {
  const YAML::Node n = lgl::parse_yaml("a: {a: 1}\nb:\n  - {a: 2}\n  - {a: 3}\n", "in.yaml");
  EXPECT_EQ(n["a"]["a"].as<int>(), 1);
  EXPECT_EQ(n["b"][1]["a"].as<int>(), 3);
  EXPECT_TRUE(lgl::parse_yaml("", "in.yaml").IsNull());
}

TEST(ParseYaml, AliasesAreCheckedOnceWhereTheyAreDefined) {
  // A self-referencing alias made the check recurse until the stack overflowed.
  EXPECT_TRUE(lgl::parse_yaml("lanes: &x [*x]\n", "in.yaml")["lanes"].IsSequence());
  // Nested aliases: 10^8 references in a few hundred bytes, each level walked once.
  std::string laughs = "l0: &a0 {k: 1}\n";
  for (int level = 1; level <= 8; ++level) {
    laughs += fmt::format("l{}: &a{} [", level, level);
    for (int r = 0; r < 10; ++r) laughs += fmt::format("{}*a{}", r ? ", " : "", level - 1);
    laughs += "]\n";
  }
  EXPECT_TRUE(lgl::parse_yaml(laughs, "in.yaml")["l8"].IsSequence());
  // A repeat inside an aliased mapping is named where the mapping is written.
  EXPECT_EQ(yaml_error("base: &b {x: 1, x: 2}\nother: *b\n"), "in.yaml:1:17: base.x: duplicate key");
}

TEST(ParseYaml, AKeyThatIsNoNameIsNamedWithItsLine) {
  EXPECT_EQ(yaml_error("episodes: 2\n? [a, b]\n: 1\n"), "in.yaml:2:3: a key must be a name, got a sequence");
  EXPECT_EQ(yaml_error("idm:\n  ~: 1\n"), "in.yaml:2:3: idm: a key must be a name, got null");
  EXPECT_EQ(yaml_error("runs:\n  - {{a: 1}: 2}\n"), "in.yaml:2:6: runs[0]: a key must be a name, got a mapping");
  EXPECT_EQ(yaml_error(": 1\n"), "in.yaml:1:1: a key must be a name, got null");  // an empty key is null
  // Quoted, numeric and boolean-looking keys are names (scalars).
  EXPECT_EQ(lgl::parse_yaml("\"~\": 1\n2: 3\ntrue: 4\n", "in.yaml").size(), 3u);
}

TEST(ParseYaml, SyntaxErrorsNameTheSourceAndLine) {
  EXPECT_EQ(yaml_error("a: 1\nb: [1, 2\n").rfind("in.yaml:", 0), 0u);
  EXPECT_NE(yaml_error("a: 1\nb: [1, 2\n").find("bad YAML"), std::string::npos);
  // yaml-cpp's own message for its recursion limit is "bad file"
  const std::string deep = yaml_error("a: " + std::string(600, '[') + std::string(600, ']') + "\n");
  EXPECT_NE(deep.find("in.yaml:1:"), std::string::npos) << deep;
  EXPECT_NE(deep.find("bad YAML: nested too deeply"), std::string::npos) << deep;
}

}  // namespace

// What a file says, not how: comments, layout, quoting and key order do not change it; a value, a key or an
// element's position does.
TEST(CanonicalYaml, IgnoresCommentsLayoutAndKeyOrderButNotValues) {
  const auto canon = [](const std::string& text) { return lgl::canonical_yaml(lgl::parse_yaml(text, "t")); };
  const std::string base = canon("density: 0.5\nidm:\n  comfort_acc_max: 3.0\nlist: [a, b]\n");
  EXPECT_EQ(base, R"({"density":"0.5","idm":{"comfort_acc_max":"3.0"},"list":["a","b"]})");
  EXPECT_EQ(canon("# a comment\nlist:\n  - a\n  - 'b'\nidm: {comfort_acc_max: \"3.0\"}  # [m/s^2]\ndensity:   0.5\n"), base);
  EXPECT_NE(canon("density: 0.5\nidm:\n  comfort_acc_max: 2.5\nlist: [a, b]\n"), base);
  EXPECT_NE(canon("density: 0.5\nidm:\n  comfort_acc_max: 3.0\nlist: [b, a]\n"), base);
  EXPECT_NE(canon("density: 0.5\nidm:\n  comfort_acc_min: 3.0\nlist: [a, b]\n"), base);
  EXPECT_EQ(canon(""), "~");
  // a scalar that looks like structure stays a scalar
  EXPECT_NE(canon("a: \"{b: 1}\"\n"), canon("a: {b: 1}\n"));
}

TEST(YamlScalar, IntegersAreDecimalAndMustFit) {
  const YAML::Node doc = lgl::parse_yaml("a: 010\nb: 0x10\nc: 1e3\nd: -3\ne: 4294967296\nf: +7\ng: [1]\nh: 2.5\n", "t.yaml");
  EXPECT_EQ(lgl::yaml_scalar<int>(doc["a"], "a", "an integer"), 10);  // yaml-cpp alone: 8
  EXPECT_EQ(lgl::yaml_scalar<int>(doc["d"], "d", "an integer"), -3);
  EXPECT_EQ(lgl::yaml_scalar<int>(doc["f"], "f", "an integer"), 7);
  EXPECT_EQ(lgl::yaml_scalar<std::int64_t>(doc["e"], "e", "an integer"), 4294967296LL);
  EXPECT_EQ(message_of([&] { (void)lgl::yaml_scalar<int>(doc["b"], "b", "an integer"); }), "b: expected an integer, got '0x10'");
  EXPECT_EQ(message_of([&] { (void)lgl::yaml_scalar<int>(doc["c"], "c", "an integer"); }), "c: expected an integer, got '1e3'");
  EXPECT_EQ(message_of([&] { (void)lgl::yaml_scalar<int>(doc["e"], "e", "an integer"); }), "e: expected an integer, got '4294967296'");
  EXPECT_EQ(message_of([&] { (void)lgl::yaml_scalar<std::uint64_t>(doc["d"], "d", "a count"); }), "d: expected a count, got '-3'");
  EXPECT_EQ(message_of([&] { (void)lgl::yaml_scalar<int>(doc["g"], "g", "an integer"); }), "g: expected an integer");
  EXPECT_DOUBLE_EQ(lgl::yaml_scalar<double>(doc["h"], "h", "a number"), 2.5);
  EXPECT_DOUBLE_EQ(lgl::yaml_scalar<double>(doc["a"], "a", "a number"), 10.0);
}

TEST(DecimalNumber, OnlyPlainDecimalNumbers) {
  for (const char* ok : {"1", "-2.5", "+.5", "5.", "1e3", "2.5E-3", "0"}) EXPECT_TRUE(lgl::is_decimal_number(ok)) << ok;
  for (const char* bad : {"", "-", ".", "e3", "1e", "1e+", "0x10", "0x1p-1", "inf", "nan", "1.2.3", " 1", "1 ", "1e3.5"})
    EXPECT_FALSE(lgl::is_decimal_number(bad)) << bad;
}

// A second document was dropped without a word (YAML::Load reads the first): `lanes: 4 --- lanes: 3` ran with 4.
TEST(ParseYaml, ASecondDocumentIsAnErrorNamingItsLine) {
  EXPECT_EQ(yaml_error("lanes: 4\n---\nlanes: 3\n"), "in.yaml:2:1: a second YAML document ('---'); a file holds one");
  EXPECT_EQ(yaml_error("a: 1\n--- # two\n\n# c\nb: 2\n"), "in.yaml:2:1: a second YAML document ('---'); a file holds one");
  EXPECT_EQ(yaml_error("a: 1\n---\n"), "in.yaml:2:1: a second YAML document ('---'); a file holds one");  // empty
  EXPECT_EQ(yaml_error("a: |\n  ---\n  x\n---\nb: 1\n"), "in.yaml:4:1: a second YAML document ('---'); a file holds one");
  // one document, with its optional start and end markers, or none at all
  EXPECT_EQ(yaml_error("---\na: 1\n"), "");
  EXPECT_EQ(yaml_error("a: 1\n...\n"), "");
  EXPECT_EQ(yaml_error("a: |\n  ---\n  x\n"), "");
  EXPECT_EQ(yaml_error(""), "");
  EXPECT_TRUE(lgl::parse_yaml("# nothing\n", "in.yaml").IsNull());
  EXPECT_EQ(lgl::parse_yaml("---\nlanes: 4\n", "in.yaml")["lanes"].as<int>(), 4);
}

// yaml-cpp's LoadAll never returned on a ',' outside a flow collection (the config fuzzer, fuzz/config_inputs.cpp:
// `lgl sim --config` hung on a file holding ","). Now it is an error naming the place; before, this test hung.
TEST(ParseYaml, AStrayCommaIsAnErrorNotAHang) {
  EXPECT_EQ(yaml_error(","), "in.yaml:1:1: bad YAML: unexpected ',' (a second document without '---')");
  EXPECT_EQ(yaml_error(", lanes: 4"), "in.yaml:1:1: bad YAML: unexpected ',' (a second document without '---')");
  EXPECT_EQ(yaml_error("# c\n  ,\n"), "in.yaml:2:3: bad YAML: unexpected ',' (a second document without '---')");
  EXPECT_NE(yaml_error("a: 1\n,\n"), "");  // yaml-cpp's own error: end of map not found
  // The fuzzer's next find: yaml-cpp's line and column past the end of the text's line (an out_of_range escaped).
  const char bytes[] = "\"\0\0\0\0\n\n0{\"eQ\"\0\0\0\0\n\n0\xd3XX-XXH";
  EXPECT_EQ(yaml_error(std::string(bytes, sizeof bytes - 1)), "in.yaml:1:11: bad YAML: unexpected text (a second document without '---')");
}
