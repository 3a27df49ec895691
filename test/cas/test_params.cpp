// CAS parameters: the shipped cas.yaml, scenario overrides, bad values.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "auvsil/cas/params_yaml.hpp"
#include "auvsil/config/cas_limits.hpp"

namespace auvsil::cas {
namespace {

std::string write_tmp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(CasParamsYaml, ShippedFileHasTable11_1Defaults) {
  const CasParams p = load_params(AUVSIL_CAS_YAML, "");
  EXPECT_TRUE(p.enabled);
  EXPECT_DOUBLE_EQ(p.critical_distance_m, 10.0);
  EXPECT_DOUBLE_EQ(p.min_surface_distance_m, 15.0);
  EXPECT_DOUBLE_EQ(p.reflexive_backtrack_m, 30.0);
  EXPECT_DOUBLE_EQ(p.reflexive_climb_m, 30.0);
  EXPECT_DOUBLE_EQ(p.edge_distance_m, 20.0);
  EXPECT_NEAR(p.pitch_limit_rad, 60.0 * M_PI / 180, 1e-12);
  EXPECT_NEAR(p.ice_max_overhang_rad, 70.0 * M_PI / 180, 1e-12);
  EXPECT_NEAR(p.pitch_radius_m(2.05), 30.0, 0.5);
}

TEST(CasParamsYaml, ScenarioBlockOverrides) {
  const std::string sc =
      write_tmp("cas_sc.yaml", "name: x\ncas:\n  enabled: false\n  critical_distance_m: 12.5\n");
  const CasParams p = load_params(AUVSIL_CAS_YAML, sc);
  EXPECT_FALSE(p.enabled);
  EXPECT_DOUBLE_EQ(p.critical_distance_m, 12.5);
  EXPECT_DOUBLE_EQ(p.edge_distance_m, 20.0);  // untouched keys keep cas.yaml's values
}

TEST(CasParamsYaml, BadValuesNameFileKeyAndRange) {
  CasParams p;
  try {
    apply_yaml(YAML::Load("critical_distance_m: -3"), "f.yaml", p);
    FAIL();
  } catch (const ParamError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("f.yaml"), std::string::npos);
    EXPECT_NE(m.find("critical_distance_m"), std::string::npos);
    EXPECT_NE(m.find("[0, 50]"), std::string::npos);  // config/cas_limits.hpp
  }
  EXPECT_THROW(apply_yaml(YAML::Load("critcal_distance_m: 3"), "f.yaml", p), ParamError);  // typo
  EXPECT_THROW(apply_yaml(YAML::Load("edge_distance_m: abc"), "f.yaml", p), ParamError);
  EXPECT_THROW(apply_yaml(YAML::Load("pitch_limit_deg: 95"), "f.yaml", p), ParamError);
  // The FLS geometry is the sonar's (config/sensors/sonar.yaml), not a CAS key.
  EXPECT_THROW(apply_yaml(YAML::Load("fls_mount_body_m: [1, 2, 3]"), "f.yaml", p), ParamError);
  EXPECT_THROW(apply_yaml(YAML::Load("max_extra_loops: 1.5"), "f.yaml", p), ParamError);
  EXPECT_THROW(apply_yaml(YAML::Load("enabled: maybe"), "f.yaml", p), ParamError);
  EXPECT_THROW(load_params("/nonexistent/cas.yaml", ""), ParamError);
}

// The scenario loader checks a scenario's cas block against config/cas_limits.hpp; the CAS
// holds cas.yaml and that block to the same ranges, so a value one accepts the other does.
TEST(CasParamsYaml, Table11_1RangesAreTheScenarioLoaders) {
  for (const config::CasKeyRange& k : config::kScenarioCasKeys) {
    const std::string key(k.name);
    for (const double v : {k.lo, k.hi}) {
      CasParams p;
      EXPECT_NO_THROW(apply_yaml(YAML::Load(key + ": " + std::to_string(v)), "f.yaml", p)) << key;
    }
    for (const double v : {k.lo - 0.5, k.hi + 0.5}) {
      CasParams p;
      EXPECT_THROW(apply_yaml(YAML::Load(key + ": " + std::to_string(v)), "f.yaml", p), ParamError)
          << key << " = " << v;
    }
  }
}

// Found by fuzzing (test/fuzz/crashes/yaml): a cas.yaml or scenario that is one scalar (or a
// list) made yaml-cpp's operator[] throw BadSubscript, whose message names no file.
TEST(CasParamsYaml, ADocumentThatIsNotAMapIsRefusedByFile) {
  const std::string good = write_tmp("cas_ok.yaml", "enabled: true\n");
  for (const char* text : {"b Rugged terrain avoidance\n", "[1, 2, 3]\n", "just words\n"}) {
    const std::string path = write_tmp("cas_scalar.yaml", text);
    for (const auto& [cas, scenario] : {std::pair{path, std::string()}, std::pair{good, path}}) {
      try {
        load_params(cas, scenario);
        FAIL() << text;
      } catch (const ParamError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_TRUE(load_params(good, "").enabled);
}

}  // namespace
}  // namespace auvsil::cas
