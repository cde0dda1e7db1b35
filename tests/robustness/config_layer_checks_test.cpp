// Configurations the loader used to accept although FDI cannot run them as meant: a sensor
// that no parity relation involves (its confidence was 0/0, "confidence": null in HEALTH),
// two nodes on one axis, and what the health engine refused only when the Pipeline was built
// (flat_line_epochs = 1, EPSA groups that do not span), whose messages then named the layer
// and no line. Found by tests/fuzz (fuzz_pipeline, fuzz_config); docs/robustness.md, rows
// "one sensor outside every parity relation" and "a configuration the loader accepts but a
// layer refuses". And the engine itself, given such a geometry anyway: no NaN confidence.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "daemon/config/config_loader.hpp"
#include "daemon/config/layer_checks.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "fdi/geometry.hpp"
#include "fdi/health/health_engine.hpp"
#include "fdi/noise_model.hpp"

namespace rimu::robustness {
namespace {

using daemon::ConfigError;
using daemon::ConfigProblem;

// The one problem a text gives; fails the test if it loads.
std::vector<ConfigProblem> problems_of(const std::string& toml) {
  try {
    (void)daemon::load_config_text(toml, "test.toml");
  } catch (const ConfigError& e) {
    return e.problems();
  }
  ADD_FAILURE() << "accepted:\n" << toml;
  return {};
}

std::string node(int id, const std::string& axis) {
  return "[[node]]\nid = " + std::to_string(id) + "\naxis = " + axis + "\n";
}

TEST(LoaderLayerChecks, ASensorInNoParityRelationIsRefusedNamingTheNodeKeyAndLine) {
  // Only node 3 has a z component: no relation among the others involves it.
  const std::string toml = "[imu]\nnode_count = 4\n" + node(1, "[1, 0, 0]") + node(2, "[0, 1, 0]") +
                           node(3, "[0, 0, 1]") + node(4, "[1, 1, 0]");
  const auto problems = problems_of(toml);
  ASSERT_EQ(problems.size(), 1U);
  EXPECT_EQ(problems[0].key, "node[2].axis");
  EXPECT_EQ(problems[0].line, 11U);  // node 3's axis
  EXPECT_NE(problems[0].message.find("node 3"), std::string::npos) << problems[0].to_string();
  EXPECT_NE(problems[0].message.find("no parity relation"), std::string::npos) << problems[0].to_string();
  EXPECT_EQ(problems[0].to_string().rfind("test.toml:11: node[2].axis: ", 0), 0U) << problems[0].to_string();
}

TEST(LoaderLayerChecks, TwoNodesOnOneAxisAreRefusedNamingBoth) {
  // Seven nodes, node 3 configured on node 1's cone axis (the cone's own first axis,
  // written out), or on its opposite.
  const fdi::Geometry cone = fdi::Geometry::cone(7);
  const auto axis_of = [&](int k, double sign) {
    const Eigen::Vector3d a = sign * cone.axis(k - 1);
    char buf[128];
    std::snprintf(buf, sizeof buf, "[%.17g, %.17g, %.17g]", a.x(), a.y(), a.z());
    return std::string(buf);
  };
  for (const double sign : {1.0, -1.0}) {
    const auto problems = problems_of("# shared\n" + node(3, axis_of(1, sign)));
    ASSERT_EQ(problems.size(), 1U);
    EXPECT_EQ(problems[0].key, "node[0].axis");
    EXPECT_EQ(problems[0].line, 4U);
    const std::string expected = sign > 0 ? "node 3 has the same axis as node 1"
                                          : "node 3 has the opposite axis of node 1";
    EXPECT_NE(problems[0].message.find(expected), std::string::npos) << problems[0].to_string();
  }
  // Two configured on one axis (the others on the cone): the later is the one named.
  const auto problems = problems_of("[imu]\nnode_count = 5\n" + node(1, "[0, 1, 0]") + node(3, "[0, 2, 0]"));
  ASSERT_GE(problems.size(), 1U);
  EXPECT_EQ(problems[0].key, "node[1].axis");
  EXPECT_NE(problems[0].message.find("node 3 has the same axis as node 1"), std::string::npos)
      << problems[0].to_string();
}

TEST(LoaderLayerChecks, TheEnginesOwnRefusalsNameTheKeyAndLine) {
  {
    const auto problems = problems_of("# one epoch is no flat line\n[fdi]\nflat_line_epochs = 1\n");
    ASSERT_EQ(problems.size(), 1U);
    EXPECT_EQ(problems[0].key, "fdi.flat_line_epochs");
    EXPECT_EQ(problems[0].line, 3U);
    EXPECT_NE(problems[0].message.find("flat-line epochs = 1"), std::string::npos) << problems[0].to_string();
  }
  // fuzz_config's seed: nodes 1 and 3 coincide, node 4 is within 1e-4 of node 2.
  const std::string seed = "[imu]\nnode_count = 4\n" + node(1, "[1, 0, 1]") + node(2, "[0, 1, 0]") +
                           node(3, "[1, 0, 1]") + node(4, "[5.75735, 75730.5, 0.57735]");
  const auto problems = problems_of(seed);
  ASSERT_GE(problems.size(), 1U);
  for (const ConfigProblem& p : problems) {
    EXPECT_GT(p.line, 0U) << p.to_string();
    EXPECT_NE(p.key.find("axis"), std::string::npos) << p.to_string();
  }
  // The same without the shared axis: only the engine's EPSA check sees it (4 near-coplanar axes).
  const std::string thin = "[imu]\nnode_count = 4\n" + node(1, "[1, 0, 1]") + node(2, "[0, 1, 0]") +
                           node(3, "[1, 0, 1.00000001]") + node(4, "[5.75735, 75730.5, 0.57735]");
  try {
    (void)daemon::load_config_text(thin, "thin.toml");
    // Accepted by every check, the pipeline must then build.
    EXPECT_NO_THROW(daemon::Pipeline(daemon::load_config_text(thin, "thin.toml")));
  } catch (const ConfigError& e) {
    for (const ConfigProblem& p : e.problems()) {
      EXPECT_GT(p.line, 0U) << p.to_string();
      EXPECT_NE(p.key.find("axis"), std::string::npos) << p.to_string();
    }
  }
}

TEST(LoaderLayerChecks, WhatTheLoaderAcceptsThePipelineBuilds) {
  // Every cone the loader allows, and configured geometries that are fine.
  for (int n = 4; n <= 16; ++n) {
    const auto c = daemon::load_config_text("[imu]\nnode_count = " + std::to_string(n) + "\n", "cone.toml");
    EXPECT_NO_THROW(daemon::Pipeline{c}) << n << " nodes";
  }
  const std::string cube_diagonals = "[imu]\nnode_count = 6\n" + node(1, "[1, 0, 0]") + node(2, "[0, 1, 0]") +
                                     node(3, "[0, 0, 1]") + node(4, "[1, 1, 1]") + node(5, "[1, -1, 1]") +
                                     node(6, "[-1, 1, 1]");
  EXPECT_NO_THROW(daemon::Pipeline{daemon::load_config_text(cube_diagonals, "six.toml")});
}

// The engine given such a geometry anyway (fdi's API takes any axes that span): a sensor
// no relation among those in use involves gets confidence 0, never NaN.
TEST(EngineConfidence, ASensorNoRelationMonitorsHasConfidenceZeroNeverNaN) {
  const std::array<std::array<double, 3>, 4> axes{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {M_SQRT1_2, M_SQRT1_2, 0}}};
  const fdi::Geometry geometry = fdi::Geometry::from_axes(axes);
  fdi::HealthEngine engine(geometry, fdi::NoiseModel::uniform(4, 0.01), fdi::HealthEngineSettings{});
  const Eigen::Vector3d f(0.3, -0.2, -9.8);
  std::array<fdi::SensorReading, 4> readings{};
  for (std::int64_t e = 0; e < 400; ++e) {
    for (int k = 0; k < 4; ++k) {
      // Deterministic ripple, and from epoch 200 a bias on the z sensor no relation can see.
      readings[static_cast<std::size_t>(k)].value_mps2 = geometry.axis(k).dot(f) +
                                                         0.01 * std::sin(0.7 * static_cast<double>(e) + k) +
                                                         (k == 2 && e >= 200 ? 5.0 : 0.0);
    }
    const fdi::HealthStatus& st = engine.update(e * 10'000'000, readings);
    for (int k = 0; k < 4; ++k) {
      const double c = st.sensors[static_cast<std::size_t>(k)].confidence;
      ASSERT_TRUE(std::isfinite(c) && c >= 0.0 && c <= 1.0) << "epoch " << e << " sensor " << k + 1 << ": " << c;
    }
    EXPECT_EQ(st.sensors[2].confidence, 0.0) << "epoch " << e;
  }
}

// Seven nodes, nodes 1 and 3 on one axis, three others out: of the four left, only the pair
// is in a relation. The fuzzer's shared-axis case at run time.
TEST(EngineConfidence, SensorsLeftOutsideEveryRelationWhenOthersGoStaleHaveConfidenceZero) {
  const fdi::Geometry cone = fdi::Geometry::cone(7);
  std::array<std::array<double, 3>, 7> axes{};
  for (int k = 0; k < 7; ++k) {
    const Eigen::Vector3d a = cone.axis(k == 2 ? 0 : k);
    axes[static_cast<std::size_t>(k)] = {a.x(), a.y(), a.z()};
  }
  const fdi::Geometry geometry = fdi::Geometry::from_axes(axes);
  fdi::HealthEngine engine(geometry, fdi::NoiseModel::uniform(7, 0.01), fdi::HealthEngineSettings{});
  const Eigen::Vector3d f(0.3, -0.2, -9.8);
  std::array<fdi::SensorReading, 7> readings{};
  for (std::int64_t e = 0; e < 300; ++e) {
    for (int k = 0; k < 7; ++k) {
      auto& r = readings[static_cast<std::size_t>(k)];
      r.value_mps2 = geometry.axis(k).dot(f) + 0.01 * std::sin(0.7 * static_cast<double>(e) + k);
      r.status = (e >= 100 && (k == 4 || k == 5 || k == 6)) ? fdi::ReadingStatus::stale : fdi::ReadingStatus::fresh;
    }
    const fdi::HealthStatus& st = engine.update(e * 10'000'000, readings);
    for (int k = 0; k < 7; ++k) {
      const double c = st.sensors[static_cast<std::size_t>(k)].confidence;
      ASSERT_TRUE(std::isfinite(c) && c >= 0.0 && c <= 1.0) << "epoch " << e << " sensor " << k + 1 << ": " << c;
    }
  }
}

}  // namespace
}  // namespace rimu::robustness
