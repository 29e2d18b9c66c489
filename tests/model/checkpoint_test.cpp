// Tests model/checkpoint.cpp: archives are written atomically and read back, and a module loaded
// from an archive of another shape is refused instead of silently taking the archive's shapes.
#include "model/checkpoint.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>


namespace lidarad::model {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lidarad-test-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Checkpoint, ArchiveRoundTripKeepsTensorsRngAndCounters) {
  const fs::path dir = temp_dir("checkpoint_roundtrip");
  torch::nn::Linear net(4, 3);
  std::mt19937_64 rng(7);
  rng.discard(11);
  {
    torch::serialize::OutputArchive ar;
    torch::serialize::OutputArchive sub;
    net->save(sub);
    ar.write("net", sub);
    write_rng(ar, "rng", rng);
    write_counter(ar, "steps", 12345);
    save_archive_atomically(ar, (dir / "a.pt").string());
  }
  EXPECT_FALSE(fs::exists(dir / ("a.pt.tmp." + std::to_string(::getpid()))));
  torch::nn::Linear other(4, 3);
  std::mt19937_64 rng2;
  torch::serialize::InputArchive ar;
  load_archive(ar, (dir / "a.pt").string());
  torch::serialize::InputArchive sub;
  ar.read("net", sub);
  load_module_checked(*other, sub, "net");
  EXPECT_TRUE(torch::equal(other->weight, net->weight));
  read_rng(ar, "rng", &rng2);
  EXPECT_EQ(rng2(), rng());
  EXPECT_EQ(read_counter(ar, "steps"), 12345);
  fs::remove_all(dir);
}

TEST(Checkpoint, LoadModuleCheckedRefusesTensorsOfAnotherShape) {
  const fs::path dir = temp_dir("checkpoint_shapes");
  torch::nn::Linear small(4, 3);
  {
    torch::serialize::OutputArchive ar;
    small->save(ar);
    save_archive_atomically(ar, (dir / "small.pt").string());
  }
  torch::nn::Linear wide(5, 3);
  torch::serialize::InputArchive ar;
  load_archive(ar, (dir / "small.pt").string());
  try {
    load_module_checked(*wide, ar, "wide");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("checkpoint: wide: tensor 'weight' has a different shape"), std::string::npos) << msg;
    EXPECT_NE(msg.find("expected [3, 5]"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

TEST(Checkpoint, LoadArchiveNamesAMissingOrGarbageFile) {
  const fs::path dir = temp_dir("checkpoint_garbage");
  torch::serialize::InputArchive ar;
  try {
    load_archive(ar, (dir / "none.pt").string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file not found: " + (dir / "none.pt").string()), std::string::npos) << e.what();
  }
  std::ofstream(dir / "junk.pt") << "not a zip archive";
  try {
    load_archive(ar, (dir / "junk.pt").string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read " + (dir / "junk.pt").string()), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lidarad::model
