// Tests model/lidar_ad_options.cpp: defaults, YAML round trip and rejection, the method table.
#include "model/lidar_ad_options.h"

#include <gtest/gtest.h>

namespace lidarad::model {
namespace {

TEST(LidarAdOptions, DefaultsAreTheSpecOnes) {
  const LidarAdOptions o;
  EXPECT_DOUBLE_EQ(o.risk.sigma_l_m, 10.0);
  EXPECT_DOUBLE_EQ(o.risk.kappa_max_per_m, 1.0 / 15.0);
  EXPECT_DOUBLE_EQ(o.risk.v_max_kmh, 80.0);
  EXPECT_DOUBLE_EQ(o.risk.w_lidar + o.risk.w_nav + o.risk.w_ego, 1.0);
  EXPECT_DOUBLE_EQ(o.dlir.lambda_off, 5e-4);
  EXPECT_DOUBLE_EQ(o.dlir.loss_scale, 0.05);
  EXPECT_FALSE(o.dlir.detach_embedding);
  EXPECT_DOUBLE_EQ(o.rawm.eps, 1e-4);
  EXPECT_DOUBLE_EQ(o.rawm.max_residual, 1.0);
  EXPECT_EQ(o.arc.horizon, 10);
  EXPECT_DOUBLE_EQ(o.arc.temperature, 0.1);
  EXPECT_DOUBLE_EQ(o.arc.loss_scale, 0.1);
  EXPECT_TRUE(o.arc.detach_target);
  EXPECT_NO_THROW(o.validate());
}

TEST(LidarAdOptions, YamlRoundTripKeepsEveryField) {
  LidarAdOptions o;
  o.risk.sigma_l_m = 7.5;
  o.risk.curvature_source = CurvatureSource::kCheckpointHeading;
  o.risk.block_normalisation = RiskBlockNormalisation::kNone;
  o.dlir.units = 32;
  o.dlir.detach_embedding = true;
  o.rawm.max_residual = 0.5;
  o.arc.horizon = 15;
  o.arc.temperature = 0.2;
  const std::string text = lidar_ad_options_to_yaml_string(o);
  const LidarAdOptions back = lidar_ad_options_from_yaml_string(text);
  EXPECT_EQ(lidar_ad_options_to_yaml_string(back), text);
  EXPECT_DOUBLE_EQ(back.risk.sigma_l_m, 7.5);
  EXPECT_EQ(back.risk.curvature_source, CurvatureSource::kCheckpointHeading);
  EXPECT_EQ(back.risk.block_normalisation, RiskBlockNormalisation::kNone);
  EXPECT_EQ(back.dlir.units, 32);
  EXPECT_TRUE(back.dlir.detach_embedding);
  EXPECT_DOUBLE_EQ(back.rawm.max_residual, 0.5);
  EXPECT_EQ(back.arc.horizon, 15);
  EXPECT_DOUBLE_EQ(back.arc.temperature, 0.2);
  EXPECT_DOUBLE_EQ(back.risk.w_lidar, 1.0 / 3.0);  // 17 digits survive the text form
}

TEST(LidarAdOptions, PartialYamlKeepsDefaults) {
  const auto o = lidar_ad_options_from_yaml_string("arc: {horizon: 5}\n");
  EXPECT_EQ(o.arc.horizon, 5);
  EXPECT_DOUBLE_EQ(o.arc.temperature, 0.1);
  EXPECT_EQ(o.dlir.units, 0);  // inherit the world model's units
  EXPECT_EQ(o.dlir.resolved(128).units, 128);
  EXPECT_EQ(lidar_ad_options_from_yaml_string("dlir: {units: 48}").dlir.resolved(128).units, 48);
  EXPECT_EQ(lidar_ad_options_from_yaml_string("").arc.horizon, 10);
}

TEST(LidarAdOptions, RejectsUnknownKeysWrongTypesAndBadValues) {
  try {
    lidar_ad_options_from_yaml_string("dlir: {lambda_of: 0.1}\n");
    FAIL() << "an unknown key was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lambda_of"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("lambda_off"), std::string::npos);  // lists the known keys
  }
  EXPECT_THROW(lidar_ad_options_from_yaml_string("arcs: {horizon: 3}\n"), std::invalid_argument);
  EXPECT_THROW(lidar_ad_options_from_yaml_string("arc: {horizon: many}\n"), std::invalid_argument);
  EXPECT_THROW(lidar_ad_options_from_yaml_string("arc: {horizon: 0}\n"), std::invalid_argument);
  EXPECT_THROW(lidar_ad_options_from_yaml_string("risk: {curvature_source: guess}\n"), std::invalid_argument);
  EXPECT_THROW(lidar_ad_options_from_yaml_string("risk: 3\n"), std::invalid_argument);
  EXPECT_THROW(lidar_ad_options_from_yaml_string("[1, 2]\n"), std::invalid_argument);
}

TEST(LidarAdOptions, MethodTableMatchesTheSpec) {
  const auto& methods = lidar_ad_methods();
  ASSERT_EQ(methods.size(), 5u);
  const auto& full = lidar_ad_method("lidar-ad").components;
  EXPECT_EQ(full.representation, RepresentationKind::kDlir);
  EXPECT_EQ(full.action, ActionParametrisation::kResidual);
  EXPECT_EQ(full.transition_input, TransitionInputKind::kActionEmbedding);
  EXPECT_TRUE(full.arc);
  EXPECT_EQ(lidar_ad_method("lidar-ad-no-dlir").components.representation, RepresentationKind::kBarlow);
  EXPECT_EQ(lidar_ad_method("lidar-ad-no-resact").components.action, ActionParametrisation::kAbsolute);
  EXPECT_EQ(lidar_ad_method("lidar-ad-no-resact").components.transition_input, TransitionInputKind::kActionEmbedding);
  EXPECT_EQ(lidar_ad_method("lidar-ad-no-rawm-emb").components.transition_input, TransitionInputKind::kAction);
  EXPECT_TRUE(lidar_ad_method("lidar-ad-no-rawm-emb").components.arc);
  EXPECT_FALSE(lidar_ad_method("lidar-ad-no-arc").components.arc);
  // every ablation differs from the full model in exactly one component
  for (size_t i = 1; i < methods.size(); ++i) {
    const auto& c = methods[i].components;
    const int diffs = (c.representation != full.representation) + (c.action != full.action) +
                      (c.transition_input != full.transition_input) + (c.arc != full.arc);
    EXPECT_EQ(diffs, 1) << methods[i].name;
  }
  EXPECT_TRUE(is_lidar_ad_method("lidar-ad-no-arc"));
  EXPECT_FALSE(is_lidar_ad_method("dreamerv3"));
  try {
    lidar_ad_method("lidar-ad-no-everything");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lidar-ad-no-rawm-emb"), std::string::npos);
  }
}

}  // namespace
}  // namespace lidarad::model
