// Scene files: every example parses; each kind of error names the file, line and field.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "firmware/control/scene_toml.hpp"

using namespace exo::control;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SceneToml, ExamplesParse) {
  const char* files[] = {"wall", "button", "yoyo", "mass", "clay"};
  const PrimitiveKind kinds[] = {PrimitiveKind::kWall, PrimitiveKind::kButton, PrimitiveKind::kYoyo,
                                 PrimitiveKind::kMass, PrimitiveKind::kClay};
  for (int i = 0; i < 5; ++i) {
    const std::string path = std::string("scenes/") + files[i] + ".toml";
    const std::string text = slurp(path);
    ASSERT_FALSE(text.empty()) << path << " (run from the repository root)";
    Scene s;
    SceneParseError e;
    ASSERT_TRUE(parse_scene_toml(text, path, s, e)) << e.message.data();
    EXPECT_EQ(s.count, 1);
    EXPECT_EQ(s.prims[0].kind, kinds[i]) << path;
  }
}

TEST(SceneToml, WallValues) {
  Scene s;
  SceneParseError e;
  ASSERT_TRUE(parse_scene_toml(slurp("scenes/wall.toml"), "wall.toml", s, e)) << e.message.data();
  EXPECT_STREQ(s.name.data(), "wall");
  EXPECT_STREQ(s.prims[0].name.data(), "floor");
  EXPECT_DOUBLE_EQ(s.prims[0].wall.pos_m, 0.010);
  EXPECT_DOUBLE_EQ(s.prims[0].wall.k_npm, 2333.0);
  EXPECT_EQ(s.prims[0].wall.side, Side::kAbove);
  EXPECT_FALSE(s.admission_override);
}

// The PUMA's wall for the mass (Fig. 3-13): parsed, validated (a unit normal or none).
TEST(SceneToml, MassWall) {
  Scene s;
  SceneParseError e;
  ASSERT_TRUE(parse_scene_toml(slurp("scenes/mass_wall.toml"), "mass_wall.toml", s, e)) << e.message.data();
  const MassParams& m = s.prims[0].mass;
  EXPECT_EQ(m.mass_kg, 10.0);
  EXPECT_TRUE(m.has_wall());
  EXPECT_EQ(m.wall_ny, 1.0);
  EXPECT_EQ(m.wall_offset_m, 0.1);
  EXPECT_EQ(m.wall_k_npm, 0.0);
  EXPECT_TRUE(validate(s).ok());
  EXPECT_FALSE(parse_scene_toml(slurp("scenes/mass.toml"), "mass.toml", s, e) && s.prims[0].mass.has_wall());
  ASSERT_TRUE(parse_scene_toml(slurp("scenes/mass_wall.toml"), "mass_wall.toml", s, e));
  s.prims[0].mass.wall_nx = 0.5;  // |n| = 1.118
  const SceneError v = validate(s);
  EXPECT_FALSE(v.ok());
  EXPECT_STREQ(v.field.data(), "wall_nx");
  s.prims[0].mass.wall_nx = 0.0;
  s.prims[0].mass.wall_k_npm = -1.0;
  EXPECT_STREQ(validate(s).field.data(), "wall_k_npm");
}

// The mass's rotation (eq. 3.5): parsed; an inertia of 0 is "off", anything else within limits.
TEST(SceneToml, MassRotation) {
  Scene s;
  SceneParseError e;
  ASSERT_TRUE(parse_scene_toml("name='r'\n[[primitive]]\nname='tool'\nkind='mass'\nmass_kg=5\ninertia_kgm2=0.05\n"
                               "angular_b_nms=0.2\nmax_angular_speed_radps=1.5\n",
                               "r.toml", s, e))
      << e.message.data();
  const MassParams& m = s.prims[0].mass;
  EXPECT_EQ(m.inertia_kgm2, 0.05);
  EXPECT_EQ(m.angular_b_nms, 0.2);
  EXPECT_EQ(m.max_angular_speed_radps, 1.5);
  EXPECT_TRUE(validate(s).ok());
  s.prims[0].mass.inertia_kgm2 = 0.0;
  EXPECT_TRUE(validate(s).ok());
  s.prims[0].mass.inertia_kgm2 = 0.001;  // too light to follow
  EXPECT_STREQ(validate(s).field.data(), "inertia_kgm2");
  s.prims[0].mass.inertia_kgm2 = 0.05;
  s.prims[0].mass.max_angular_speed_radps = 10.0;
  EXPECT_STREQ(validate(s).field.data(), "max_angular_speed_radps");
}

// The PUMA's admittance modes (section 3.2): parsed; a bad mode, a divider that is not a whole
// number and stiffness or damping out of range are refused naming file, line and field.
TEST(SceneToml, MassModes) {
  Scene s;
  SceneParseError e;
  ASSERT_TRUE(parse_scene_toml("name='d'\n[[primitive]]\nname='m'\nkind='mass'\nmass_kg=5\nmode='dual_loop'\n"
                               "k_npm=5e4\nforce_divider=3\nrate_b_nspm=300\n",
                               "d.toml", s, e))
      << e.message.data();
  const MassParams& m = s.prims[0].mass;
  EXPECT_EQ(m.mode, MassMode::kDualLoop);
  EXPECT_EQ(m.k_npm, 5e4);
  EXPECT_EQ(m.force_divider, 3.0);
  EXPECT_EQ(m.rate_b_nspm, 300.0);
  EXPECT_TRUE(validate(s).ok());
  EXPECT_FALSE(parse_scene_toml("name='d'\n[[primitive]]\nname='m'\nkind='mass'\nmode='impedance'\n", "d.toml", s, e));
  EXPECT_NE(std::string(e.message.data()).find("d.toml:5:6: m.mode: must be \"acceleration\""), std::string::npos)
      << e.message.data();
  struct Bad {
    const char* field_text;
    const char* message;
  } bad[] = {{"force_divider=2.5", "d.toml:6:15: m.force_divider: must be a whole number"},
             {"k_npm=50", "d.toml:6:7: m.k_npm: below its minimum"},
             {"rate_b_nspm=1e6", "d.toml:6:13: m.rate_b_nspm: above its maximum"}};
  for (const Bad& b : bad) {
    const std::string text = std::string("name='d'\n[[primitive]]\nname='m'\nkind='mass'\nmass_kg=5\n") + b.field_text + "\n";
    EXPECT_FALSE(parse_scene_toml(text, "d.toml", s, e)) << b.field_text;
    EXPECT_NE(std::string(e.message.data()).find(b.message), std::string::npos) << e.message.data();
  }
}

TEST(SceneToml, IntegersAreNumbers) {
  Scene s;
  SceneParseError e;
  ASSERT_TRUE(parse_scene_toml("name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m=0\nk_npm=1000\n", "x", s, e))
      << e.message.data();
  EXPECT_DOUBLE_EQ(s.prims[0].wall.k_npm, 1000.0);
}

struct BadCase {
  const char* text;
  unsigned line;
  const char* field;
};

TEST(SceneToml, ErrorsNameFileLineField) {
  const BadCase cases[] = {
      {"name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m=0\nk_npm=1e9\n", 6, "k_npm"},
      {"name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m=0\nk_npn=100\n", 6, "k_npn"},
      {"name='a'\n[[primitive]]\nname='w'\nkind='wal'\npos_m=0\n", 4, "kind"},
      {"name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m='x'\nk_npm=1\n", 5, "pos_m"},
      {"name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m=0\nside='left'\nk_npm=1\n", 6, "side"},
      {"name='a'\n[[primitive]]\nname='w'\nkind='wall'\nk_npm=1\n", 2, "pos_m"},
      {"name='a'\n[[primitive]]\nname='b'\nkind='button'\npos_m=0\nx2_m=0.02\nx3_m=0.01\n", 7, "x3_m"},
      {"name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m=0\nk_npm=nan\n", 6, "k_npm"},
      {"name='a'\nfoo=1\n", 2, "foo"},
      {"name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m=0\nk_npm=1\n[[primitive]]\nname='w'\nkind='wall'\n"
       "pos_m=0\nk_npm=1\n",
       8, "name"},
      {"name='a'\n[[primitive]\n", 2, "syntax"},
  };
  for (const BadCase& bc : cases) {
    Scene s;
    SceneParseError e;
    EXPECT_FALSE(parse_scene_toml(bc.text, "bad.toml", s, e)) << bc.text;
    EXPECT_EQ(e.line, bc.line) << bc.text << "\n" << e.message.data();
    EXPECT_STREQ(e.scene.field.data(), bc.field) << e.message.data();
    EXPECT_NE(std::string(e.message.data()).find("bad.toml:"), std::string::npos) << e.message.data();
  }
}

TEST(SceneToml, RangeErrorCarriesValueAndLimit) {
  Scene s;
  SceneParseError e;
  ASSERT_FALSE(parse_scene_toml("name='a'\n[[primitive]]\nname='w'\nkind='wall'\npos_m=0\nk_npm=30000\n", "f", s, e));
  EXPECT_STREQ(e.scene.primitive.data(), "w");
  EXPECT_DOUBLE_EQ(e.scene.value, 30000.0);
  EXPECT_DOUBLE_EQ(e.scene.limit, SceneLimits::kMaxStiffnessNpm);
}

TEST(SceneToml, TooManyPrimitives) {
  std::string t = "name='a'\n";
  for (int i = 0; i < 9; ++i) t += "[[primitive]]\nname='w" + std::to_string(i) + "'\nkind='wall'\npos_m=0\nk_npm=1\n";
  Scene s;
  SceneParseError e;
  EXPECT_FALSE(parse_scene_toml(t, "f", s, e));
  EXPECT_STREQ(e.scene.field.data(), "primitive");
}

// Inputs on which toml++ 3.3 aborts (an assertion; undefined behaviour with NDEBUG), found by
// tests/fuzz/fuzz_scene_toml: refused by the line check before the library reads them, with the
// line and column of the offending character. The process survives each (the test runs on).
TEST(SceneToml, InputsTheTomlLibraryDoesNotSurviveAreRefusedWithTheirPlace) {
  struct Case {
    const char* text;
    std::uint32_t line, column;
  };
  const Case cases[] = {
      {"name='a'\n[[=\n", 2, 3},                                   // parse_key's assertion
      {"name='a'\n[\r\0x]]\n", 2, 2},                               // the same through a CR
      {"name='a'\nb_nspm = [[[[{{}}}}]]]]\n", 2, 10},                // parse_value's assertion
      {"name='a'\n[[primitive]]\nname='w'\nkind=\xc3\xa9\n", 4, 6},  // U+00E9: TOML_UNREACHABLE
      {"name='caf\xc3\xa9'\n", 1, 10},
      {"name='''a'''\n", 1, 6},
  };
  for (const Case& c : cases) {
    Scene s;
    SceneParseError e;
    EXPECT_FALSE(parse_scene_toml(c.text, "bad.toml", s, e)) << c.text;
    EXPECT_EQ(e.line, c.line) << e.message.data();
    EXPECT_EQ(e.column, c.column) << e.message.data();
    EXPECT_STREQ(e.scene.field.data(), "syntax") << e.message.data();
  }
  // Comments may hold any UTF-8, CR LF line ends are fine.
  Scene s;
  SceneParseError e;
  EXPECT_TRUE(parse_scene_toml("# 5 \xc2\xb5m \xe2\x80\x94 ok\r\nname='a' # \xc3\xa9\r\n[[primitive]]\r\nname='w'\r\nkind='wall'\r\n"
                               "pos_m=0\r\nk_npm=1000\r\n",
                               "ok.toml", s, e))
      << e.message.data();
}
