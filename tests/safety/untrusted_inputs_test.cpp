// Untrusted inputs given to the built lidarad program (docs/safety.md): ScenarioNet pickles that
// carry code, pickles outside the reader's allow-list, failed imports (nothing may stay behind) and
// numeric command-line options that make no sense. Every case runs the real program.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "support/run_program.h"
#include "support/test_paths.h"

namespace lidarad {
namespace {

namespace fs = std::filesystem;

using testing::lidarad;
using testing::ProgramRun;
using testing::quoted;
using testing::run_shell;

std::string real_pickle() {
  return testing::shared_data_dir() + "/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl";
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class UntrustedInputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  /// Runs a Python snippet with /usr/bin/python3 (numpy, pickle, os imported; DIR = the test
  /// folder, SRC = the real ScenarioNet pickle).
  void python(const std::string& body) {
    const fs::path script = dir_ / "make.py";
    std::ofstream(script) << "import os, pickle, sys, numpy as np\nDIR = " << quoted(dir_.string())
                          << "\nSRC = " << quoted(real_pickle()) << "\n"
                          << body << "\n";
    const ProgramRun r = run_shell("/usr/bin/python3 " + quoted(script.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }

  ProgramRun import(const std::string& kind, const fs::path& input, const fs::path& out,
                    const std::string& extra = "") {
    return lidarad("import " + kind + " " + quoted(input.string()) + " --out " +
                   quoted(out.string()) + " " + extra);
  }

  fs::path dir_;
};

// The payloads: each one, when unpickled by Python's own pickle.load, runs os.system('touch
// MARKER') (the test checks that first, so the payloads are real).
constexpr const char* kPayloads = R"PY(
MARKER = os.path.join(DIR, 'MARKER')
class Touch:
    def __reduce__(self):
        return (os.system, ('touch ' + MARKER,))
class ViaImport:  # builtins.__import__('os').system(...) is two REDUCEs on builtins only
    def __reduce__(self):
        return (eval, ("__import__('os').system('touch %s')" % MARKER,))
real = pickle.load(open(SRC, 'rb'))
real['metadata']['payload'] = Touch()  # a real scenario, the payload deep inside it
with open(os.path.join(DIR, 'evil.pkl'), 'wb') as f: pickle.dump(Touch(), f, protocol=4)
with open(os.path.join(DIR, 'evil_p2.pkl'), 'wb') as f: pickle.dump(Touch(), f, protocol=2)
with open(os.path.join(DIR, 'evil_eval.pkl'), 'wb') as f: pickle.dump(ViaImport(), f, protocol=4)
with open(os.path.join(DIR, 'evil_inside.pkl'), 'wb') as f: pickle.dump(real, f, protocol=4)
)PY";

TEST_F(UntrustedInputs, ScenarioNetPicklePayloadRunsNothingAndExits2) {
  LIDARAD_REQUIRE_SHARED_DATA();
  python(kPayloads);
  const fs::path marker = dir_ / "MARKER";
  struct Case {
    const char* file;
    const char* callable;
  };
  const std::vector<Case> cases = {{"evil.pkl", "posix.system"},
                                   {"evil_p2.pkl", "posix.system"},
                                   {"evil_eval.pkl", "builtins.eval"},
                                   {"evil_inside.pkl", "posix.system"}};
  for (const Case& c : cases) {
    // control: Python's own unpickler runs the payload
    fs::remove(marker);
    const ProgramRun plain = run_shell("/usr/bin/python3 -c \"import pickle; pickle.load(open('" +
                                       (dir_ / c.file).string() + "', 'rb'))\"");
    ASSERT_TRUE(fs::exists(marker)) << c.file << ": the payload did not run under pickle.load\n"
                                    << plain.output;
    fs::remove(marker);

    const fs::path out = dir_ / "out";
    const ProgramRun r = import("scenarionet", dir_ / c.file, out);
    EXPECT_EQ(r.exit_code, 2) << c.file << "\n" << r.output;
    EXPECT_FALSE(fs::exists(marker)) << c.file << ": importing it ran its payload";
    EXPECT_EQ(r.output.rfind("error: " + (dir_ / c.file).string() + ": refused pickle: it asks "
                             "for the Python callable " + c.callable, 0), 0u)
        << r.output;
    EXPECT_NE(r.output.find("nothing was run"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.file << ": the refused import left " << out;
  }
}

TEST_F(UntrustedInputs, ScenarioNetPickleOutsideTheAllowListIsRefused) {
  LIDARAD_REQUIRE_SHARED_DATA();
  python(R"PY(
import collections, io
def dump(name, obj, protocol=4):
    with open(os.path.join(DIR, name), 'wb') as f: pickle.dump(obj, f, protocol=protocol)
deep = []
for _ in range(100): deep = [deep]
dump('deep.pkl', deep)
loop = []; loop.append(loop)
dump('loop.pkl', loop)
dump('object_array.pkl', np.array([1, 'a', None], dtype=object))
dump('structured.pkl', np.zeros(3, dtype=[('a', 'f4'), ('b', 'i4')]))
dump('protocol0.pkl', {'a': 1}, protocol=0)
dump('defaultdict_factory.pkl', collections.defaultdict(os.getcwd))
class P(pickle.Pickler):
    def persistent_id(self, obj): return 'x' if obj == 'ref' else None
b = io.BytesIO(); P(b, protocol=4).dump({'k': 'ref'})
open(os.path.join(DIR, 'persistent.pkl'), 'wb').write(b.getvalue())
open(os.path.join(DIR, 'garbage.pkl'), 'wb').write(b'\x80\x04' + bytes(range(256)) * 4)
class Repr:  # str() of a list of 10^5 references to one 1 kB string: a 100 MB repr from 200 kB
    def __reduce__(self): return (str, (['a' * 1000] * 100000,))
dump('repr_amplifier.pkl', Repr())
# found by fuzz/fuzz_scenarionet_reader.py: a flipped exponent bit puts a lane 10^300 m away, and
# sampling it every 5 m asked numpy for 100 TiB
real = pickle.load(open(SRC, 'rb'))
lane = next(f for f in real['map_features'].values() if f.get('type') == 'LANE_SURFACE_STREET')
lane['polyline'] = lane['polyline'].astype('f8') * 1e300
dump('far_lane.pkl', real)
open(os.path.join(DIR, 'newobj_str.pkl'), 'wb').write(b'\x80\x04\x8c\x08builtins\x8c\x03str\x93)\x81.')
)PY");
  struct Case {
    const char* file;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"deep.pkl", "refused pickle: containers nested more than 32 deep"},
      {"loop.pkl", "(or a container holding itself)"},
      {"object_array.pkl", "refused pickle: numpy dtype |O (object) in a numpy.dtype call"},
      {"structured.pkl", "refused pickle: numpy dtype |V8 (void64) in a numpy.dtype call"},
      {"protocol0.pkl", "not a pickle of protocol 2 to 5"},
      {"defaultdict_factory.pkl", "the Python callable posix.getcwd"},
      {"persistent.pkl", "refused pickle: opcode BINPERSID"},
      {"garbage.pkl", "corrupt or truncated pickle"},
      {"repr_amplifier.pkl", "refused pickle: builtins.str called on list"},
      {"newobj_str.pkl", "NEWOBJ class argument must be a type"},
      {"far_lane.pkl", "a map feature has coordinates beyond 1e+07 m"},
  };
  for (const Case& c : cases) {
    const ProgramRun r = import("scenarionet", dir_ / c.file, dir_ / "out");
    EXPECT_EQ(r.exit_code, 2) << c.file << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.file << "\n" << r.output;
    EXPECT_EQ(r.output.find("Traceback"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << c.file;
  }
}

TEST_F(UntrustedInputs, RealScenarioNetFileImportsInEveryPickleProtocol) {
  LIDARAD_REQUIRE_SHARED_DATA();
  python(R"PY(
d = pickle.load(open(SRC, 'rb'))
for p in (2, 3, 5):
    with open(os.path.join(DIR, 'p%d.pkl' % p), 'wb') as f: pickle.dump(d, f, protocol=p)
)PY");
  const ProgramRun ref = import("scenarionet", real_pickle(), dir_ / "out", "--name ref");
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  // the net file's header names netconvert's (temporary) input files: compare from <net on
  const auto net_body = [](const std::string& s) { return s.substr(std::min(s.find("<net "), s.size())); };
  const std::string tracks = read_file(dir_ / "out" / "ref.tracks.json");
  const std::string net = net_body(read_file(dir_ / "out" / "ref.net.xml"));
  ASSERT_GT(tracks.size(), 10000u);
  ASSERT_GT(net.size(), 10000u);
  for (const char* p : {"p2", "p3", "p5"}) {
    const ProgramRun r = import("scenarionet", dir_ / (std::string(p) + ".pkl"), dir_ / "out");
    ASSERT_EQ(r.exit_code, 0) << p << "\n" << r.output;
    EXPECT_EQ(net_body(read_file(dir_ / "out" / (std::string(p) + ".net.xml"))), net) << p;
    EXPECT_EQ(read_file(dir_ / "out" / (std::string(p) + ".tracks.json")), tracks) << p;
  }
}

TEST_F(UntrustedInputs, FailedImportsLeaveNothingBehind) {
  LIDARAD_REQUIRE_SHARED_DATA();
  const std::string osm = read_file(testing::shared_data_dir() + "/osm/monaco_place_darmes_roundabout.osm");
  std::ofstream(dir_ / "truncated.osm") << osm.substr(0, osm.size() / 3);
  std::ofstream(dir_ / "empty.xodr").flush();
  std::ofstream(dir_ / "garbage.pkl") << "this is not a pickle";
  std::ofstream(dir_ / "road.osm") << "<?xml version=\"1.0\"?>\n<OpenDRIVE>\n</OpenDRIVE>\n";
  struct Case {
    const char* kind;
    const char* file;
    int exit_code;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"osm", "truncated.osm", 2, "truncated.osm:"},  // file:line: not a well-formed ...
      {"opendrive", "empty.xodr", 2, "empty OpenDRIVE file"},
      {"osm", "road.osm", 2, "road.osm:2: expected an OpenStreetMap file with a <osm> root element, got <OpenDRIVE>"},
      {"scenarionet", "garbage.pkl", 2, "not a pickle of protocol 2 to 5"},
      {"osm", "missing.osm", 2, "missing.osm"},
  };
  for (const Case& c : cases) {
    const fs::path fresh = dir_ / "fresh";  // does not exist before: must not exist after
    ProgramRun r = import(c.kind, dir_ / c.file, fresh);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.file << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.file << "\n" << r.output;
    EXPECT_FALSE(fs::exists(fresh)) << c.file << ": left " << fresh;

    const fs::path used = dir_ / "used";  // exists with a file: keeps it, gets nothing new
    fs::create_directories(used);
    std::ofstream(used / "keep.txt") << "mine";
    r = import(c.kind, dir_ / c.file, used, "--keep-intermediate");
    EXPECT_EQ(r.exit_code, c.exit_code) << c.file << "\n" << r.output;
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(used)) left.push_back(e.path().filename().string());
    const std::string stem = fs::path(c.file).stem().string();
    for (const auto& name : left) {
      EXPECT_TRUE(name == "keep.txt" || name == stem + ".import") << c.file << ": left " << name;
    }
    EXPECT_EQ(read_file(used / "keep.txt"), "mine");
    fs::remove_all(used);
  }

  // a dataset folder imports whole or not at all: its second scenario is garbage
  const fs::path dataset = dir_ / "dataset";
  fs::create_directories(dataset);
  fs::create_symlink(real_pickle(), dataset / "a.pkl");
  fs::copy_file(dir_ / "garbage.pkl", dataset / "b.pkl");
  const ProgramRun r = import("scenarionet", dataset, dir_ / "fresh");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("b.pkl: not a pickle"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "fresh")) << "the failed dataset import left a.pkl's files";
}

TEST_F(UntrustedInputs, NumericOptionsOutOfRangeAreRefusedBeforeAnythingRuns) {
  const std::string scenario = quoted(testing::scenario_path("straight"));
  const std::string out = quoted((dir_ / "run").string());
  struct Case {
    std::string args;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"eval --scenario " + scenario + " --out " + out + " --episodes 0", "--episodes: must be an integer >= 1, got 0"},
      {"eval --scenario " + scenario + " --out " + out + " --episodes -3", "--episodes: must be an integer >= 1, got -3"},
      {"eval --scenario " + scenario + " --out " + out + " --seed -1", "--seed: Value -1 not in range 0 to 2147483647"},
      {"eval --scenario " + scenario + " --out " + out + " --lidar-dropout 1.5", "--lidar-dropout: Value 1.5 not in range"},
      {"eval --scenario " + scenario + " --out " + out + " --lidar-noise -0.1", "--lidar-noise: must be a number >= 0"},
      {"eval --scenario " + scenario + " --out " + out + " --port 70000", "--port: Value 70000 not in range 0 to 65535"},
      {"--threads 0 eval --scenario " + scenario + " --out " + out, "--threads: must be an integer >= 1, got 0"},
      {"--threads -4 eval --scenario " + scenario + " --out " + out, "--threads: must be an integer >= 1, got -4"},
      {"train --agent sac --scenario " + scenario + " --out " + out + " --steps 0", "--steps: must be an integer >= 1, got 0"},
      {"train --agent sac --scenario " + scenario + " --out " + out + " --steps -5", "--steps: must be an integer >= 1, got -5"},
      {"train --agent sac --scenario " + scenario + " --out " + out + " --eval-every -1", "--eval-every: must be an integer >= 0"},
      {"train --agent sac --scenario " + scenario + " --out " + out + " --checkpoint-every 0", "--checkpoint-every: must be an integer >= 1"},
      {"train --agent sac --scenario " + scenario + " --out " + out + " --log-every 0", "--log-every: must be an integer >= 1"},
      {"train --agent sac --scenario " + scenario + " --out " + out + " --eval-episodes 0", "--eval-episodes: must be an integer >= 1"},
      {"scenarios build " + scenario + " --seeds 3 -1", "--seeds: Value -1 not in range 0 to 2147483647"},
  };
  for (const Case& c : cases) {
    const ProgramRun r = lidarad(c.args);
    EXPECT_EQ(r.exit_code, 105) << c.args << "\n" << r.output;  // CLI11's ValidationError
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "run")) << c.args;
  }
  // the last seed of an evaluation must still be one SUMO takes
  const ProgramRun r = lidarad("eval --scenario " + scenario + " --out " + out + " --seed 2147483647 --episodes 2");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("runs seeds past 2147483647"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  // --help says what is accepted
  const ProgramRun help = lidarad("eval --help");
  EXPECT_NE(help.output.find("--episodes INT:INT>=1"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("--seed UINT:INT in [0 - 2147483647]"), std::string::npos) << help.output;
}

// `train --resume` takes every setting from the run's config.yaml, so an option given beside it
// (which it would ignore) is refused before the run directory is read; --steps is the exception.
TEST_F(UntrustedInputs, ResumeRefusesOptionsItWouldIgnore) {
#ifndef LIDARAD_WITH_MODEL
  GTEST_SKIP() << "built without the model library (LIDARAD_BUILD_MODEL=OFF): no lidarad train";
#else
  const std::string run = quoted((dir_ / "no-such-run").string());
  ProgramRun r = lidarad("train --resume " + run + " --steps 10 --backend traci --eval-every 5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("only --steps may be given with it (got --eval-every, --backend)"), std::string::npos)
      << r.output;
  // --steps alone passes this check and reaches the run directory
  r = lidarad("train --resume " + run + " --steps 10");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not a training run"), std::string::npos) << r.output;
#endif
}

// A checkpoint damaged on disk (one flipped bit, a truncated file) is refused by `eval` and by
// `train --resume` with exit 2 and the damaged file's name, before anything of it is loaded;
// restored, it loads again.
TEST_F(UntrustedInputs, DamagedCheckpointIsRefusedByEvalAndResume) {
#ifndef LIDARAD_WITH_MODEL
  GTEST_SKIP() << "built without the model library (LIDARAD_BUILD_MODEL=OFF): no lidarad train";
#else
  const fs::path scenario = dir_ / "short.yaml";
  std::ofstream(scenario) << "name: short\nmap:\n  net: " << testing::net_path("straight")
                          << "\nroute:\n  from: east\ntraffic:\n  density: 0.0\ntask:\n  horizon: 60\n";
  const fs::path run = dir_ / "run";
  ProgramRun r = lidarad("train --agent ppo --scenario " + quoted(scenario.string()) +
                         " --steps 120 --checkpoint-every 60 --eval-every 0 --eval-episodes 1 --out " + quoted(run.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream latest(run / "checkpoints" / "latest");
  std::string name;
  ASSERT_TRUE(latest >> name);
  const fs::path archive = run / "checkpoints" / name / "agent" / "ppo.pt";
  const std::string good = read_file(archive);
  ASSERT_GT(good.size(), 1000u);
  const std::string eval = "eval --checkpoint " + quoted(run.string()) + " --scenario " + quoted(scenario.string()) + " --episodes 1";
  const std::string resume = "train --resume " + quoted(run.string()) + " --steps 240";

  std::string flipped = good;
  flipped[good.size() / 2] = static_cast<char>(flipped[good.size() / 2] ^ 0x10);  // inside a tensor's bytes
  std::ofstream(archive, std::ios::binary | std::ios::trunc) << flipped;
  for (const std::string& cmd : {eval, resume}) {
    r = lidarad(cmd);
    EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find(archive.string() + ": checkpoint file damaged: CRC-32"), std::string::npos) << r.output;
  }
  std::ofstream(archive, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() - 100);
  r = lidarad(eval);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("(truncated or overwritten)"), std::string::npos) << r.output;

  std::ofstream(archive, std::ios::binary | std::ios::trunc) << good;
  r = lidarad(eval);
  EXPECT_EQ(r.exit_code, 0) << r.output;
#endif
}

}  // namespace
}  // namespace lidarad
