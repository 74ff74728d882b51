#include "engine/config.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>

namespace genu {
namespace {

constexpr const char* kBase = R"(
[implant.femur]
distal_radius_mm = 40.0
name = "pcr"
[implant.femur.inner]
x_mm = 1.5
[activity]
tibia_lean_poly_deg = [0.0, 0.25]
settle = true
)";

Config Base() {
  Config c;
  c.MergeToml(kBase, "base.toml", true);
  return c;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, LaterLayersOverrideAndRecordTheirSource) {
  Config c = Base();
  c.MergeToml("[implant.femur]\ndistal_radius_mm = 42", "user.toml", false);
  EXPECT_EQ(c.Number("implant.femur.distal_radius_mm"), 42.0);
  EXPECT_EQ(c.entries().at("implant.femur.distal_radius_mm").source, "user.toml");
  c.Set("implant.femur.distal_radius_mm=43.5");
  EXPECT_EQ(c.Number("implant.femur.distal_radius_mm"), 43.5);
  c.Set("implant.femur.name=cr");
  EXPECT_EQ(c.String("implant.femur.name"), "cr");
}

TEST(Config, UnknownKeyListsTheValidOnes) {
  Config c = Base();
  const std::string e =
      ErrorOf([&] { c.MergeToml("[implant.femur]\ndistal_radius = 1", "user.toml", false); });
  EXPECT_NE(e.find("user.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key implant.femur.distal_radius"), std::string::npos) << e;
  EXPECT_NE(e.find("distal_radius_mm"), std::string::npos) << e;
}

TEST(Config, WrongTypeNamesKeyValueAndExpectedKind) {
  Config c = Base();
  const std::string e = ErrorOf([&] { c.Set("implant.femur.distal_radius_mm=\"big\""); });
  EXPECT_NE(e.find("implant.femur.distal_radius_mm"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
}

TEST(Config, RangeAndFinitenessRulesNameTheRule) {
  Config c = Base();
  c.Set("implant.femur.distal_radius_mm=-3");
  std::string e = ErrorOf([&] { c.Number("implant.femur.distal_radius_mm", 10.0, 80.0); });
  EXPECT_NE(e.find("= -3"), std::string::npos) << e;
  EXPECT_NE(e.find("must lie in [10, 80]"), std::string::npos) << e;
  EXPECT_NE(e.find("--set"), std::string::npos) << e;
  c.Set("implant.femur.distal_radius_mm=nan");
  e = ErrorOf([&] { c.Number("implant.femur.distal_radius_mm"); });
  EXPECT_NE(e.find("must be finite"), std::string::npos) << e;
}

TEST(Config, MalformedTomlGivesLineAndColumn) {
  Config c = Base();
  const std::string e = ErrorOf([&] { c.MergeToml("[implant\nx = 1", "bad.toml", false); });
  EXPECT_NE(e.find("bad.toml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed TOML"), std::string::npos) << e;
}

TEST(Config, ChildrenAndRoundTripThroughToml) {
  const Config c = Base();
  EXPECT_EQ(c.Children("implant.femur"),
            (std::vector<std::string>{"distal_radius_mm", "inner", "name"}));
  // A table's keys come out under one header even when a sub-table sorts between them.
  Config again;
  again.MergeToml(c.ToToml(), "printed.toml", true);
  EXPECT_EQ(again.ToToml(), c.ToToml());
  EXPECT_EQ(again.Numbers("activity.tibia_lean_poly_deg"), (std::vector<double>{0.0, 0.25}));
  EXPECT_TRUE(again.Bool("activity.settle"));
}

TEST(Config, CollectingReportsEveryProblemOfAFileWithItsSource) {
  Config c = Config::Defaults();
  c.CollectProblems();
  c.MergeToml(R"(
[implant.femur]
distal_radius = 40.0
coronal_radius_mm = "wide"
[implant.placement]
tibial_slope_deg = nan
[subject.ligaments.lcl]
stiffness_n_per_mm = -5.0
)",
              "bad.toml", false);
  EXPECT_EQ(c.problems().size(), 2u);  // unknown key and wrong kind, found while merging
  // Reading continues with stand-ins and records the range and finiteness rules.
  EXPECT_EQ(c.Number("implant.femur.coronal_radius_mm"), 25.0);  // the embedded default
  c.Number("implant.placement.tibial_slope_deg");
  EXPECT_EQ(c.Number("subject.ligaments.lcl.stiffness_n_per_mm", 0.0, 1e5), 0.0);  // clamped
  const std::string e = ErrorOf([&] { c.ThrowIfProblems(); });
  EXPECT_NE(e.find("bad.toml: unknown key implant.femur.distal_radius"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.toml: implant.femur.coronal_radius_mm = 'wide': expected a number"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("bad.toml: implant.placement.tibial_slope_deg = nan: must be finite"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("bad.toml: subject.ligaments.lcl.stiffness_n_per_mm = -5: must lie in"),
            std::string::npos)
      << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 3) << e;
  EXPECT_TRUE(c.problems().empty());
}

TEST(Config, TypeKeysSelectTheirSectionTemplate) {
  Config c = Config::Defaults();
  EXPECT_EQ(c.String("implant.type"), "pcr");
  EXPECT_EQ(c.String("activity.type"), "deep_knee_bend");
  const std::string e = ErrorOf([&] { c.Set("implant.type=hinge"); });
  EXPECT_NE(e.find("implant.type = \"hinge\": unknown type (valid: "), std::string::npos) << e;
  EXPECT_NE(e.find("pcr"), std::string::npos) << e;
  EXPECT_EQ(c.String("implant.type"), "pcr");  // unchanged
}

constexpr const char* kLigament = R"(
origin_body = "femur"
origin_mm = [0.0, 0.0, 30.0]
insertion_body = "tibia"
insertion_mm = [0.0, -40.0, 35.0]
stiffness_n_per_mm = 60.0
reference_pose_strain = 0.02
e1_strain = 0.03
damping_s = 0.003
)";

TEST(Config, AFileNamingASubjectBringsItsOwnMemberSets) {
  Config c = Config::Defaults();
  ASSERT_GT(c.Children("subject.ligaments").size(), 5u);
  c.MergeToml(std::string("[subject]\nname = \"jw\"\n[subject.ligaments.fcl]\n") + kLigament,
              "jw.toml", false);
  EXPECT_EQ(c.Children("subject.ligaments"), std::vector<std::string>{"fcl"});
  EXPECT_TRUE(c.Children("subject.muscles").empty());
  EXPECT_EQ(c.entries().at("subject.ligaments.fcl.origin_mm").source, "jw.toml");
  EXPECT_EQ(c.Number("subject.body_mass_kg"), 79.5);  // other subject keys merge
  // --set never replaces the sets.
  c.Set("subject.name=jw2");
  EXPECT_EQ(c.Children("subject.ligaments"), std::vector<std::string>{"fcl"});
}

TEST(Config, ANewMemberAddsToTheSetAndMustBeComplete) {
  Config c = Config::Defaults();
  const size_t n = c.Children("subject.ligaments").size();
  c.MergeToml(std::string("[subject.ligaments.extra]\n") + kLigament, "add.toml", false);
  EXPECT_EQ(c.Children("subject.ligaments").size(), n + 1);
  const std::string e = ErrorOf([&] {
    c.MergeToml("[subject.ligaments.half]\norigin_body = \"femur\"\nstiffness_n_per_mm = 1.0\n",
                "half.toml", false);
  });
  EXPECT_NE(e.find("half.toml: subject.ligaments.half: a new member of subject.ligaments needs "
                   "every key (missing: "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("insertion_mm"), std::string::npos) << e;
  const std::string kind = ErrorOf(
      [&] { c.MergeToml("[subject.ligaments.k]\norigin_mm = \"x\"\n", "kind.toml", false); });
  EXPECT_NE(kind.find("expected an array of numbers"), std::string::npos) << kind;
}

}  // namespace
}  // namespace genu
