// Tests networks/net_cache.cpp: content-hash cache around netconvert, atomic writes, route checks.
#include "networks/net_cache.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "networks/block_generator.h"

namespace lidarad::networks {
namespace {

namespace fs = std::filesystem;

// A fresh cache folder per test, removed afterwards.
class NetCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lidarad_net_cache_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string dir() const { return dir_.string(); }

 private:
  fs::path dir_;
};

TEST_F(NetCacheTest, SecondBuildIsACacheHitWithoutRunningNetconvert) {
  const GeneratedMap map = generate_map("SCX", 1);
  const NetBuildResult first = build_net(map, dir());
  EXPECT_FALSE(first.cache_hit);
  ASSERT_TRUE(fs::exists(first.net_path));
  EXPECT_EQ(fs::path(first.net_path).filename().string(), first.hash + ".net.xml");
  const auto mtime = fs::last_write_time(first.net_path);

  const NetBuildResult second = build_net(generate_map("SCX", 1), dir());
  EXPECT_TRUE(second.cache_hit);
  EXPECT_EQ(second.net_path, first.net_path);
  EXPECT_EQ(fs::last_write_time(second.net_path), mtime);  // not rewritten
  // no temporary folders or logs are left behind: only <hash>.net.xml / .nod.xml / .edg.xml and
  // .con.xml (the X block's explicit lane connections)
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir())) {
    ++files;
    EXPECT_EQ(entry.path().filename().string().rfind(first.hash, 0), 0u) << entry.path();
  }
  EXPECT_EQ(files, 4);
}

TEST_F(NetCacheTest, DifferentMapsOrOptionsGetDifferentNets) {
  const NetBuildResult a = build_net(generate_map("S", 1), dir());
  const NetBuildResult b = build_net(generate_map("S", 2), dir());
  BlockGeneratorOptions narrow;
  narrow.lane_width_m = 3.0;
  const NetBuildResult c = build_net(generate_map("S", 1, narrow), dir());
  EXPECT_NE(a.hash, b.hash);
  EXPECT_NE(a.hash, c.hash);
  EXPECT_FALSE(c.cache_hit);
  // the ramp map writes a connection file, kept next to the net
  const NetBuildResult r = build_net(generate_map("r", 1), dir());
  EXPECT_TRUE(fs::exists(fs::path(dir()) / (r.hash + ".con.xml")));
}

TEST_F(NetCacheTest, ConcurrentBuildsOfOneMapAllSeeACompleteNet) {
  const GeneratedMap map = generate_map("XO", 3);
  std::vector<NetBuildResult> results(4);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < results.size(); ++i) {
    threads.emplace_back([&, i] { results[i] = build_net(map, dir()); });
  }
  for (std::thread& t : threads) t.join();
  for (const NetBuildResult& r : results) {
    EXPECT_EQ(r.net_path, results[0].net_path);
    EXPECT_TRUE(route_connects(r.net_path, map.route_edges));
  }
}

TEST_F(NetCacheTest, RouteChecksReportTheFirstBrokenLink) {
  const GeneratedMap map = generate_map("SXS", 2);
  const std::string net = build_net(map, dir()).net_path;
  EXPECT_TRUE(route_connects(net, map.route_edges));
  EXPECT_NO_THROW(require_route_connects(net, map.route_edges));

  // skipping an edge breaks the route
  std::vector<std::string> skipped{map.route_edges[0], map.route_edges[2]};
  EXPECT_FALSE(route_connects(net, skipped));
  try {
    require_route_connects(net, skipped);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("route does not connect: " + skipped[0] + " -> " +
                                         skipped[1]),
              std::string::npos)
        << e.what();
  }
  // the opposite direction is a different edge, and there are no U-turns (--no-turnarounds)
  EXPECT_FALSE(route_connects(net, {"I0_spawn", "-I0_spawn"}));
  EXPECT_TRUE(route_connects(net, {"-I0_main", "-I0_spawn"}));
  // unknown edges and empty routes
  EXPECT_FALSE(route_connects(net, {"I0_spawn", "nowhere"}));
  EXPECT_THROW(require_route_connects(net, {"nowhere"}), InputError);
  EXPECT_THROW(require_route_connects(net, {}), InputError);
  EXPECT_THROW(route_connects((fs::path(dir()) / "missing.net.xml").string(), {"a"}), InputError);
}

TEST_F(NetCacheTest, NetconvertFailureIsABackendErrorWithItsOwnMessage) {
  GeneratedMap map = generate_map("S", 1);
  map.roads[1].to = "no_such_node";  // an edge to an undefined node: netconvert refuses
  try {
    build_net(map, dir());
    FAIL() << "expected BackendError";
  } catch (const BackendError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("netconvert failed"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no_such_node"), std::string::npos) << msg;  // netconvert's own stderr
  }
  // nothing half-written stays in the cache
  for (const auto& entry : fs::directory_iterator(dir())) {
    EXPECT_EQ(entry.path().extension(), ".xml") << entry.path();
    EXPECT_EQ(entry.path().string().find(".net.xml"), std::string::npos) << entry.path();
  }
}

TEST_F(NetCacheTest, VersionAndOptionsAreReported) {
  EXPECT_NE(netconvert_version().find("netconvert"), std::string::npos) << netconvert_version();
  const std::vector<std::string> opts = netconvert_options(generate_map("S", 0));
  EXPECT_NE(std::find(opts.begin(), opts.end(), "--no-turnarounds"), opts.end());
  EXPECT_NE(std::find(opts.begin(), opts.end(), "--offset.disable-normalization"), opts.end());
}

}  // namespace
}  // namespace lidarad::networks
