// Parameter schemas: validation of TOML tables (defaults, types, ranges, choices, messages with
// file:line), and the descriptions used by `packlab describe`.
#include "packlab/error.hpp"
#include "packlab/schema.hpp"

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <stdexcept>
#include <string>
#include <string_view>

using namespace packlab;

// g++ 12 -Wextra warns about every Param member a designated initializer leaves out unless the
// member has its own initializer (`std::string unit{};`); schema.hpp's members mostly do not.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace {

// The path must not be a plain string literal: toml++ 3.3's parse(const char*, const char*) is
// ambiguous between its string_view and string&& overloads.
toml::table parse(std::string_view text) { return toml::parse(text, std::string_view{"scene.toml"}); }

Schema damping_schema() {
    Schema schema("damping", "Damping of particle motion");
    schema.add({.name = "local", .type = ParamType::real, .default_value = 0.1, .unit = "1", .min = 0.0,
                .max = 1.0, .max_exclusive = true, .doc = "non-viscous damping coefficient"});
    schema.add({.name = "viscous", .type = ParamType::real, .default_value = 0, .unit = "1", .min = 0.0,
                .doc = "viscous damping ratio"});
    schema.add({.name = "steps", .type = ParamType::integer, .default_value = std::int64_t{10}, .unit = "",
                .min = 1.0, .doc = "relaxation steps"});
    schema.add({.name = "enabled", .type = ParamType::boolean, .default_value = true, .doc = "apply damping"});
    schema.add({.name = "mode", .type = ParamType::string, .default_value = std::string("linear"),
                .choices = {"linear", "hertz"}, .doc = "contact law"});
    schema.add({.name = "radii", .type = ParamType::real_list, .default_value = std::vector<double>{1.0},
                .unit = "m", .min = 0.0, .min_exclusive = true, .doc = "radius classes"});
    schema.add({.name = "names", .type = ParamType::string_list,
                .default_value = std::vector<std::string>{}, .doc = "species names"});
    schema.add({.name = "radius", .type = ParamType::real, .unit = "m", .min = 0.0, .min_exclusive = true,
                .doc = "the particle radius"});
    return schema;
}

// The UserError message of validating `text`, or "" if it validated.
std::string error_of(std::string_view text, const std::vector<std::string>& subtables = {},
                     const std::string& where = "[damping]") {
    try {
        damping_schema().validate(parse(text), "scene.toml", where, subtables);
    } catch (const UserError& e) {
        return e.what();
    }
    return "";
}

ParamSet valid(std::string_view text, const std::vector<std::string>& subtables = {}) {
    return damping_schema().validate(parse(text), "scene.toml", "[damping]", subtables);
}

}  // namespace

TEST(Schema, DefaultsAreFilledIn) {
    const ParamSet p = valid("radius = 0.5\n");
    EXPECT_DOUBLE_EQ(p.real("radius"), 0.5);
    EXPECT_DOUBLE_EQ(p.real("local"), 0.1);
    EXPECT_DOUBLE_EQ(p.real("viscous"), 0.0);  // declared with the int literal 0
    EXPECT_EQ(p.integer("steps"), 10);
    EXPECT_TRUE(p.boolean("enabled"));
    EXPECT_EQ(p.string("mode"), "linear");
    EXPECT_EQ(p.real_list("radii"), std::vector<double>{1.0});
    EXPECT_TRUE(p.string_list("names").empty());
    EXPECT_EQ(p.values().size(), 8u);
}

TEST(Schema, GivenDistinguishesSceneValuesFromDefaults) {
    const ParamSet p = valid("radius = 0.5\nlocal = 0.1\n");
    EXPECT_TRUE(p.given("radius"));
    EXPECT_TRUE(p.given("local"));  // given even though equal to the default
    EXPECT_FALSE(p.given("viscous"));
    EXPECT_FALSE(p.given("mode"));
}

TEST(Schema, SceneValuesOverrideDefaults) {
    const ParamSet p = valid("radius = 2\nsteps = 7\nenabled = false\nmode = \"hertz\"\n"
                             "radii = [0.5, 1]\nnames = [\"glass\", \"steel\"]\n");
    EXPECT_EQ(p.integer("steps"), 7);
    EXPECT_FALSE(p.boolean("enabled"));
    EXPECT_EQ(p.string("mode"), "hertz");
    EXPECT_EQ(p.real_list("radii"), (std::vector<double>{0.5, 1.0}));
    EXPECT_EQ(p.string_list("names"), (std::vector<std::string>{"glass", "steel"}));
}

TEST(Schema, UnknownKeyNamesLineAndAllowedKeys) {
    EXPECT_EQ(error_of("# damping\nradius = 1\nalpah = 0.2\n"),
              "scene.toml:3: [damping] unknown key 'alpah'; allowed: local, viscous, steps, enabled, mode, "
              "radii, names, radius");
}

TEST(Schema, FirstProblemInFileOrderIsReported) {
    // toml::table iterates alphabetically; the message must name the earlier line.
    EXPECT_EQ(error_of("radius = 1\nzeta = 1\nalpha = 2\n").substr(0, 36),
              "scene.toml:2: [damping] unknown key ");
    EXPECT_NE(error_of("radius = 1\nzeta = 1\nalpha = 2\n").find("'zeta'"), std::string::npos);
}

TEST(Schema, WhereIsUsedVerbatim) {
    EXPECT_EQ(error_of("radius = 1\nfoo = 1\n", {}, "[[species]] #2").substr(0, 43),
              "scene.toml:2: [[species]] #2 unknown key 'f");
}

TEST(Schema, WrongTypeIsReported) {
    EXPECT_EQ(error_of("radius = 1\nlocal = \"abc\"\n"),
              "scene.toml:2: [damping] 'local' must be a real number, got string");
    EXPECT_EQ(error_of("radius = 1\nenabled = 1\n"),
              "scene.toml:2: [damping] 'enabled' must be a boolean, got integer 1");
    EXPECT_EQ(error_of("radius = 1\nmode = true\n"),
              "scene.toml:2: [damping] 'mode' must be a string, got boolean true");
    EXPECT_EQ(error_of("radius = [1]\n"), "scene.toml:1: [damping] 'radius' must be a real number, got array");
}

TEST(Schema, IntegerIsAcceptedWhereRealIsExpected) {
    const ParamSet p = valid("radius = 3\nlocal = 0\n");
    EXPECT_DOUBLE_EQ(p.real("radius"), 3.0);
    EXPECT_DOUBLE_EQ(p.real("local"), 0.0);
}

TEST(Schema, RealIsRejectedWhereIntegerIsExpected) {
    EXPECT_EQ(error_of("radius = 1\nsteps = 3.5\n"),
              "scene.toml:2: [damping] 'steps' must be an integer, got real number 3.5");
    EXPECT_EQ(error_of("radius = 1\nsteps = 3.0\n"),
              "scene.toml:2: [damping] 'steps' must be an integer, got real number 3.0");
}

TEST(Schema, InclusiveBoundAcceptsItsEdge) {
    const ParamSet p = valid("radius = 1\nlocal = 0\nviscous = 0.0\nsteps = 1\n");
    EXPECT_DOUBLE_EQ(p.real("local"), 0.0);
    EXPECT_DOUBLE_EQ(p.real("viscous"), 0.0);
    EXPECT_EQ(p.integer("steps"), 1);
}

TEST(Schema, ExclusiveBoundRejectsItsEdge) {
    EXPECT_EQ(error_of("radius = 0\n"), "scene.toml:1: [damping] 'radius' = 0 is out of range: allowed radius > 0 (the particle radius)");
    EXPECT_EQ(error_of("radius = 1\nlocal = 1.0\n"),
              "scene.toml:2: [damping] 'local' = 1 is out of range: allowed 0 <= local < 1 (non-viscous damping coefficient)");
    EXPECT_EQ(error_of("radius = 1\nlocal = 0.999\n"), "");
}

TEST(Schema, OutOfRangeBeyondTheBounds) {
    EXPECT_EQ(error_of("radius = 1\nlocal = 1.5\n"),
              "scene.toml:2: [damping] 'local' = 1.5 is out of range: allowed 0 <= local < 1 (non-viscous damping coefficient)");
    EXPECT_EQ(error_of("radius = 1\nviscous = -0.25\n"),
              "scene.toml:2: [damping] 'viscous' = -0.25 is out of range: allowed viscous >= 0 (viscous damping ratio)");
    EXPECT_EQ(error_of("radius = 1\nsteps = 0\n"),
              "scene.toml:2: [damping] 'steps' = 0 is out of range: allowed steps >= 1 (relaxation steps)");
}

TEST(Schema, NonFiniteRealsAreRejected) {
    EXPECT_EQ(error_of("radius = inf\n"), "scene.toml:1: [damping] 'radius' = inf is out of range: allowed radius > 0 (the particle radius)");
    EXPECT_EQ(error_of("radius = 1\nlocal = nan\n"),
              "scene.toml:2: [damping] 'local' = nan is out of range: allowed 0 <= local < 1 (non-viscous damping coefficient)");
    Schema unbounded("x", "");
    unbounded.add({.name = "v", .type = ParamType::real, .default_value = 0.0});
    EXPECT_THROW(unbounded.validate(parse("v = -inf\n"), "scene.toml", "[x]"), UserError);
    EXPECT_NO_THROW(unbounded.validate(parse("v = -1e300\n"), "scene.toml", "[x]"));
}

TEST(Schema, ChoicesAreEnforced) {
    EXPECT_EQ(error_of("radius = 1\nmode = \"cubic\"\n"),
              "scene.toml:2: [damping] 'mode' = \"cubic\" is not allowed: one of linear, hertz");
    EXPECT_EQ(valid("radius = 1\nmode = \"hertz\"\n").string("mode"), "hertz");
}

TEST(Schema, MissingRequiredKeyUsesTheTableLine) {
    EXPECT_EQ(error_of("local = 0.2\n"),
              "scene.toml:1: [damping] missing required key 'radius' (real, m): the particle radius");
    // A nested table reports the line of its header.
    const toml::table root = parse("title = \"x\"\n\n[damping]\nlocal = 0.2\n");
    try {
        damping_schema().validate(*root["damping"].as_table(), "scene.toml", "[damping]");
        FAIL() << "no error";
    } catch (const UserError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "scene.toml:3: [damping] missing required key 'radius' (real, m): the particle radius");
    }
}

TEST(Schema, MissingRequiredKeyWithoutSourceLineOmitsIt) {
    const toml::table table;  // built in code: no source position
    try {
        damping_schema().validate(table, "scene.toml", "[damping]");
        FAIL() << "no error";
    } catch (const UserError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "scene.toml: [damping] missing required key 'radius' (real, m): the particle radius");
    }
}

TEST(Schema, ListsAreValidatedItemByItem) {
    EXPECT_EQ(valid("radius = 1\nradii = [1, 2.5]\n").real_list("radii"), (std::vector<double>{1.0, 2.5}));
    EXPECT_TRUE(valid("radius = 1\nradii = []\n").real_list("radii").empty());
    EXPECT_EQ(error_of("radius = 1\nradii = [1, \"a\"]\n"),
              "scene.toml:2: [damping] 'radii' must be a list of real numbers, got array with string at index 1");
    EXPECT_EQ(error_of("radius = 1\nradii = [1, -2]\n"),
              "scene.toml:2: [damping] 'radii'[1] = -2 is out of range: allowed radii > 0 (radius classes)");
    EXPECT_EQ(error_of("radius = 1\nradii = [\n  1,\n  0,\n]\n"),  // line of the offending item
              "scene.toml:4: [damping] 'radii'[1] = 0 is out of range: allowed radii > 0 (radius classes)");
    EXPECT_EQ(error_of("radius = 1\nradii = 3\n"),
              "scene.toml:2: [damping] 'radii' must be a list of real numbers, got integer 3");
    EXPECT_EQ(error_of("radius = 1\nnames = [\"a\", 1]\n"),
              "scene.toml:2: [damping] 'names' must be a list of strings, got array with integer 1 at index 1");
    EXPECT_EQ(error_of("radius = 1\nnames = \"a\"\n"),
              "scene.toml:2: [damping] 'names' must be a list of strings, got string");
}

TEST(Schema, ListedSubtablesArePassedThrough) {
    const char* text = "radius = 1\n[contact]\nstiffness = 5\n";
    const ParamSet p = valid(text, {"contact"});
    EXPECT_EQ(p.values().count("contact"), 0u);
    EXPECT_DOUBLE_EQ(p.real("radius"), 1.0);
    // Not listed: an unknown key, on the line of the table header; the allowed list names subtables.
    EXPECT_EQ(error_of(text), "scene.toml:2: [damping] unknown key 'contact'; allowed: local, viscous, steps, "
                              "enabled, mode, radii, names, radius");
    EXPECT_NE(error_of("radius = 1\nbogus = 2\n", {"contact"}).find("radius, contact"), std::string::npos);
    // A table for a declared scalar key is a type error.
    EXPECT_EQ(error_of("radius = 1\n[local]\nx = 1\n"),
              "scene.toml:2: [damping] 'local' must be a real number, got table");
}

TEST(Schema, DescribeListsEveryParameter) {
    const Schema schema = damping_schema();
    const std::string text = schema.describe();
    EXPECT_EQ(text.rfind("damping: Damping of particle motion\n", 0), 0u) << text;
    for (const Param& param : schema.params()) {
        EXPECT_NE(text.find(param.name), std::string::npos) << param.name;
        EXPECT_NE(text.find(param.doc), std::string::npos) << param.doc;
    }
    EXPECT_NE(text.find("required"), std::string::npos);
    EXPECT_NE(text.find("0 <= local < 1"), std::string::npos);
    EXPECT_NE(text.find("one of: linear, hertz"), std::string::npos);
    EXPECT_NE(text.find("\"linear\""), std::string::npos);
    // Header line plus one line per parameter.
    std::size_t lines = 0;
    for (char c : text) lines += c == '\n';
    EXPECT_EQ(lines, 2 + schema.params().size()) << text;
}

TEST(Schema, AddRejectsProgrammingErrors) {
    Schema schema("x", "");
    schema.add({.name = "a", .type = ParamType::real, .default_value = 1.0});
    EXPECT_THROW(schema.add({.name = "a", .type = ParamType::integer}), std::logic_error);
    EXPECT_THROW(schema.add({.name = "b", .type = ParamType::integer, .default_value = 1.5}), std::logic_error);
    EXPECT_THROW(schema.add({.name = "c", .type = ParamType::string, .default_value = true}), std::logic_error);
    EXPECT_THROW(schema.add({.name = "d", .type = ParamType::real, .default_value = -1.0, .min = 0.0}),
                 std::logic_error);
    EXPECT_THROW(schema.add({.name = "f", .type = ParamType::string, .default_value = std::string("z"),
                             .choices = {"p", "q"}}),
                 std::logic_error);
    EXPECT_THROW(schema.add({.name = "g", .type = ParamType::real_list,
                             .default_value = std::vector<double>{1.0, -1.0}, .min = 0.0}),
                 std::logic_error);
    EXPECT_THROW(schema.add({.name = "h", .type = ParamType::integer, .default_value = std::int64_t{5},
                             .max = 4.0}),
                 std::logic_error);
    EXPECT_EQ(schema.params().size(), 1u);
    EXPECT_NO_THROW(schema.add({.name = "i", .type = ParamType::real, .default_value = 0.0, .min = 0.0}));
}

// A default on an exclusive bound means "not given" (e.g. [box] volume_fraction = 0: use the
// edge): it is a valid declaration, and the user cannot write that value.
TEST(Schema, DefaultOnAnExclusiveBoundMeansNotGiven) {
    Schema schema("box", "");
    schema.add({.name = "fraction", .type = ParamType::real, .default_value = 0.0, .min = 0.0, .max = 0.74,
                .min_exclusive = true, .doc = "volume fraction; 0 = not given"});
    const ParamSet defaults = schema.validate(parse(""), "scene.toml", "[box]");
    EXPECT_EQ(defaults.real("fraction"), 0.0);
    EXPECT_FALSE(defaults.given("fraction"));
    try {
        schema.validate(parse("fraction = 0\n"), "scene.toml", "[box]");
        ADD_FAILURE() << "fraction = 0 was accepted";
    } catch (const UserError& e) {
        EXPECT_EQ(std::string(e.what()), "scene.toml:1: [box] 'fraction' = 0 is out of range: allowed 0 < fraction "
                                         "<= 0.74 (volume fraction; 0 = not given)");
    }
    EXPECT_THROW(Schema("x", "").add({.name = "y", .type = ParamType::real, .default_value = -1.0, .min = 0.0,
                                      .min_exclusive = true}),
                 std::logic_error);
}

TEST(Schema, IntegerDefaultForRealIsStoredAsDouble) {
    Schema schema("x", "");
    schema.add({.name = "a", .type = ParamType::real, .default_value = 2});
    ASSERT_TRUE(schema.find("a")->default_value);
    EXPECT_TRUE(std::holds_alternative<double>(*schema.find("a")->default_value));
    EXPECT_DOUBLE_EQ(schema.validate(parse(""), "scene.toml", "[x]").real("a"), 2.0);
    EXPECT_EQ(schema.find("missing"), nullptr);
}

TEST(ParamSet, GettersRejectAbsentNamesAndOtherTypes) {
    ParamSet p;
    p.set("r", 1.5, true);
    p.set("n", std::int64_t{3}, false);
    EXPECT_DOUBLE_EQ(p.real("r"), 1.5);
    EXPECT_EQ(p.integer("n"), 3);
    EXPECT_TRUE(p.given("r"));
    EXPECT_FALSE(p.given("n"));
    EXPECT_THROW(p.real("nope"), std::logic_error);
    EXPECT_THROW(p.given("nope"), std::logic_error);
    EXPECT_THROW(p.integer("r"), std::logic_error);
    EXPECT_THROW(p.real("n"), std::logic_error);
    EXPECT_THROW(p.boolean("r"), std::logic_error);
    EXPECT_THROW(p.string("r"), std::logic_error);
    EXPECT_THROW(p.real_list("r"), std::logic_error);
    EXPECT_THROW(p.string_list("r"), std::logic_error);
}

TEST(Schema, DescribeRangeForms) {
    EXPECT_EQ(describe_range({.name = "local", .min = 0.0, .max = 1.0, .max_exclusive = true}), "0 <= local < 1");
    EXPECT_EQ(describe_range({.name = "radius", .min = 0.0, .min_exclusive = true}), "radius > 0");
    EXPECT_EQ(describe_range({.name = "n", .type = ParamType::integer, .min = 1.0}), "n >= 1");
    EXPECT_EQ(describe_range({.name = "x", .max = 2.5}), "x <= 2.5");
    EXPECT_EQ(describe_range({.name = "x", .max = 2.5, .max_exclusive = true}), "x < 2.5");
    EXPECT_EQ(describe_range({.name = "m", .type = ParamType::string, .choices = {"a", "b"}}), "one of: a, b");
    EXPECT_EQ(describe_range({.name = "x"}), "");
}

TEST(Schema, FormatValueForms) {
    EXPECT_EQ(format_value(0.1), "0.1");
    EXPECT_EQ(format_value(1e-7), "1e-07");
    EXPECT_EQ(format_value(2.0), "2");
    EXPECT_EQ(format_value(std::int64_t{-4}), "-4");
    EXPECT_EQ(format_value(true), "true");
    EXPECT_EQ(format_value(std::string("a\"b")), "\"a\\\"b\"");
    EXPECT_EQ(format_value(std::vector<double>{1.0, 0.25}), "[1, 0.25]");
    EXPECT_EQ(format_value(std::vector<std::string>{"x", "y"}), "[\"x\", \"y\"]");
    EXPECT_EQ(format_value(std::vector<double>{}), "[]");
}

TEST(Schema, TypeNames) {
    EXPECT_EQ(to_string(ParamType::real), "real");
    EXPECT_EQ(to_string(ParamType::integer), "integer");
    EXPECT_EQ(to_string(ParamType::string_list), "string list");
}

// A key spelled with control characters (TOML escapes allow them) is quoted as a clean excerpt:
// raw, they reached the terminal and a NUL cut the message short.
TEST(Schema, UnknownKeyWithControlCharactersIsEscaped) {
    EXPECT_EQ(error_of("\"k\\u0000\\u001b\" = 1\n").rfind("scene.toml:1: [damping] unknown key 'k\\x00\\x1B'; allowed: ", 0),
              0u)
        << error_of("\"k\\u0000\\u001b\" = 1\n");
}
