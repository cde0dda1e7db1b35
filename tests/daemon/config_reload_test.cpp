// What a reload makes of a changed configuration file (daemon/app/config_reload.hpp): which
// keys differ, which a reload applies, and the decision with its message.
#include "daemon/app/config_reload.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "daemon/config/config_loader.hpp"

namespace rimu::daemon {
namespace {

class ConfigReload : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "/reload-" + std::to_string(::getpid()) + ".toml";
    write("");
    running_ = load_config_file(path_);
  }
  void TearDown() override { std::remove(path_.c_str()); }
  void write(const std::string& text) { std::ofstream(path_, std::ios::trunc) << text; }

  std::string path_;
  DaemonConfig running_;
};

TEST_F(ConfigReload, UnchangedFile) {
  write("# only a comment now\n[fdi]\npersistence_k = 3\n");  // the default, written out
  const ReloadPlan p = plan_reload(running_, path_);
  EXPECT_EQ(p.outcome, ReloadPlan::Outcome::unchanged);
  EXPECT_TRUE(p.changed.empty());
  EXPECT_EQ(p.message, path_ + " unchanged");
}

TEST_F(ConfigReload, EngineAndRecorderSettingsApply) {
  write(
      "[fdi]\ndetector = \"modified-epsa\"\npersistence_k = 4\n[noise]\nsigma_mps2 = 0.02\n"
      "[recorder]\nenabled = true\n");
  const ReloadPlan p = plan_reload(running_, path_);
  ASSERT_EQ(p.outcome, ReloadPlan::Outcome::apply) << p.message;
  // In the CONFIG object's key order; the nodes' sigmas follow [noise] (none has its own).
  EXPECT_EQ(p.changed, (std::vector<std::string>{"fdi.detector", "fdi.persistence_k", "node[0].sigma_mps2",
                                                 "node[1].sigma_mps2", "node[2].sigma_mps2", "node[3].sigma_mps2",
                                                 "node[4].sigma_mps2", "node[5].sigma_mps2", "node[6].sigma_mps2",
                                                 "noise.sigma_mps2", "recorder.enabled"}));
  EXPECT_TRUE(p.restart_only.empty());
  EXPECT_TRUE(p.recorder_changed);
  ASSERT_TRUE(p.fresh.has_value());
  EXPECT_EQ(p.fresh->fdi.persistence_k, 4);
  EXPECT_EQ(p.message.rfind(path_ + ": applied fdi.detector, fdi.persistence_k, node[0].sigma_mps2", 0), 0U)
      << p.message;
}

TEST_F(ConfigReload, StructuralChangeNeedsARestartAndAppliesNothing) {
  write(
      "[fdi]\npersistence_k = 4\n[socket]\nmax_clients = 64\n[[source]]\nkind = \"socketcan\"\n"
      "interface = \"vcan1\"\nnodes = [1, 2, 3, 4, 5, 6, 7]\n");
  const ReloadPlan p = plan_reload(running_, path_);
  ASSERT_EQ(p.outcome, ReloadPlan::Outcome::needs_restart) << p.message;
  // The source's name is its interface's, and each node names its source.
  EXPECT_EQ(p.restart_only,
            (std::vector<std::string>{"node[0].source", "node[1].source", "node[2].source", "node[3].source",
                                      "node[4].source", "node[5].source", "node[6].source", "socket.max_clients",
                                      "source[0].interface", "source[0].name"}));
  EXPECT_FALSE(p.fresh.has_value());
  EXPECT_EQ(p.message, path_ +
                           " is valid but changes node[0].source, node[1].source, node[2].source, node[3].source, "
                           "node[4].source, node[5].source, node[6].source, socket.max_clients, "
                           "source[0].interface, source[0].name, which only a restart applies; running "
                           "configuration kept (nothing applied)");
}

TEST_F(ConfigReload, InvalidFileKeepsTheRunningOneAndSaysWhy) {
  write("[fdi]\npersistence_k = 9\npersistence_n = 5\n");
  const ReloadPlan p = plan_reload(running_, path_);
  ASSERT_EQ(p.outcome, ReloadPlan::Outcome::invalid);
  EXPECT_FALSE(p.fresh.has_value());
  EXPECT_EQ(p.message.rfind(path_ + " is not valid, running configuration kept: ", 0), 0U) << p.message;
  EXPECT_NE(p.message.find("persistence_k"), std::string::npos) << p.message;
  EXPECT_EQ(p.message.find('\n'), std::string::npos) << "one line, for STATUS=";

  std::remove(path_.c_str());
  const ReloadPlan gone = plan_reload(running_, path_);
  EXPECT_EQ(gone.outcome, ReloadPlan::Outcome::invalid) << gone.message;
}

TEST(ConfigReloadKeys, WhatAReloadCanChange) {
  for (const char* k :
       {"fdi.detector", "fdi.sequential.decision_margin", "noise.sigma_mps2", "geometry.cone_half_angle_deg",
        "node[3].axis", "node[12].sigma_mps2", "node[0].axis_from", "recorder.frames_path"}) {
    EXPECT_TRUE(runtime_changeable(k)) << k;
  }
  for (const char* k :
       {"imu.node_count", "imu.sample_rate_hz", "alignment.latency_budget_us", "can.base_id", "node[3].can_id",
        "node[3].source", "source[0].interface", "socket.path", "daemon.user", "fdi", "nodes[1].axis"}) {
    EXPECT_FALSE(runtime_changeable(k)) << k;
  }
}

}  // namespace
}  // namespace rimu::daemon
