#include "networks/net_cache.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>

#include <tinyxml2.h>

#include "core/error.h"
#include "networks/plain_xml.h"

extern char** environ;

namespace lidarad::networks {
namespace {

namespace fs = std::filesystem;

std::uint64_t fnv1a(std::uint64_t h, const std::string& s) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  // separator so that ("ab","c") and ("a","bc") differ
  h ^= 0xffU;
  h *= 0x100000001b3ULL;
  return h;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs argv[0] with stdout and stderr to log_path; returns the exit status (-1 if not started).
int run_process(const std::vector<std::string>& args, const std::string& log_path) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // netconvert warns without SUMO_HOME; point it at the packaged data when unset.
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
  if (std::getenv("SUMO_HOME") == nullptr && fs::exists("/usr/share/sumo")) {
    env_store.emplace_back("SUMO_HOME=/usr/share/sumo");
  }
  std::vector<char*> envp;
  for (std::string& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string temp_name(const std::string& hash) {
  static std::atomic<int> counter{0};
  return ".tmp-" + hash + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

}  // namespace

std::vector<std::string> netconvert_options(const GeneratedMap& map) {
  char width[32];
  std::snprintf(width, sizeof(width), "%.3f", map.lane_width_m);
  return {"--offset.disable-normalization", "true", "--no-turnarounds", "true",
          "--junctions.corner-detail", "5", "--default.junctions.radius", "10",
          "--default.lanewidth", width, "--roundabouts.guess", "false",
          "--tls.default-type", "static", "--xml-validation", "never"};
}

const std::string& netconvert_version() {
  static std::once_flag once;
  static std::string version;
  static std::string error;
  std::call_once(once, [] {
    const fs::path log = fs::temp_directory_path() /
                         ("lidarad-netconvert-version-" + std::to_string(::getpid()) + ".txt");
    const int rc = run_process({LIDARAD_NETCONVERT_BINARY, "--version"}, log.string());
    const std::string text = read_text(log.string());
    std::error_code ec;
    fs::remove(log, ec);
    if (rc != 0) {
      error = std::string("cannot run ") + LIDARAD_NETCONVERT_BINARY + " --version (exit " +
              std::to_string(rc) + "): " + text;
      return;
    }
    version = text.substr(0, text.find('\n'));
  });
  if (!error.empty()) throw BackendError(error);
  return version;
}

NetBuildResult build_net(const GeneratedMap& map, const std::string& cache_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  const PlainXml xml = to_plain_xml(map);
  const std::vector<std::string> options = netconvert_options(map);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  h = fnv1a(h, netconvert_version());
  for (const std::string& o : options) h = fnv1a(h, o);
  h = fnv1a(h, xml.nodes);
  h = fnv1a(h, xml.edges);
  h = fnv1a(h, xml.connections);
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));

  NetBuildResult result;
  result.hash = hex;
  std::error_code ec;
  fs::create_directories(cache_dir, ec);
  if (ec) throw BackendError("net cache: cannot create " + cache_dir + ": " + ec.message());
  const fs::path net = fs::path(cache_dir) / (result.hash + ".net.xml");
  result.net_path = net.string();
  if (fs::exists(net)) {
    result.cache_hit = true;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }

  const fs::path tmp = fs::path(cache_dir) / temp_name(result.hash);
  fs::create_directories(tmp, ec);
  if (ec) throw BackendError("net cache: cannot create " + tmp.string() + ": " + ec.message());
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(dir, e);
    }
  } cleanup{tmp};

  const PlainXmlPaths plain = write_plain_xml(xml, tmp.string(), "map");
  const std::string tmp_net = (tmp / "map.net.xml").string();
  std::vector<std::string> args{LIDARAD_NETCONVERT_BINARY, "--node-files", plain.nodes,
                                "--edge-files", plain.edges};
  if (!plain.connections.empty()) {
    args.push_back("--connection-files");
    args.push_back(plain.connections);
  }
  args.insert(args.end(), options.begin(), options.end());
  args.push_back("--output-file");
  args.push_back(tmp_net);
  const std::string log = (tmp / "netconvert.log").string();
  const int rc = run_process(args, log);
  if (rc != 0 || !fs::exists(tmp_net)) {
    throw BackendError("netconvert failed (exit " + std::to_string(rc) + ") for blocks " +
                       map.block_string + " seed " + std::to_string(map.seed) + ": " +
                       read_text(log));
  }
  require_route_connects(tmp_net, map.route_edges);

  // plain XML first, the net last: the net's presence marks a complete entry
  // (the plain XML is kept for inspection only, so failures to move it are ignored)
  const fs::path dir(cache_dir);
  std::error_code ignored;
  fs::rename(plain.nodes, dir / (result.hash + ".nod.xml"), ignored);
  fs::rename(plain.edges, dir / (result.hash + ".edg.xml"), ignored);
  if (!plain.connections.empty()) {
    fs::rename(plain.connections, dir / (result.hash + ".con.xml"), ignored);
  }
  fs::rename(tmp_net, net, ec);
  if (ec) throw BackendError("net cache: cannot move the net to " + net.string() + ": " + ec.message());
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

namespace {

struct NetGraph {
  std::set<std::string> edges;                               // non-internal edge ids
  std::set<std::pair<std::string, std::string>> connections; // (from, to), non-internal
};

NetGraph load_graph(const std::string& net_path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(net_path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw InputError(net_path + ": cannot read the SUMO net (" + std::string(doc.ErrorStr()) + ")");
  }
  const tinyxml2::XMLElement* root = doc.FirstChildElement("net");
  if (root == nullptr) throw InputError(net_path + ": not a SUMO net (no <net> element)");
  NetGraph g;
  for (const tinyxml2::XMLElement* e = root->FirstChildElement("edge"); e;
       e = e->NextSiblingElement("edge")) {
    const char* fn = e->Attribute("function");
    const char* id = e->Attribute("id");
    if (id && !(fn && std::strcmp(fn, "internal") == 0)) g.edges.insert(id);
  }
  for (const tinyxml2::XMLElement* c = root->FirstChildElement("connection"); c;
       c = c->NextSiblingElement("connection")) {
    const char* from = c->Attribute("from");
    const char* to = c->Attribute("to");
    if (from && to && from[0] != ':') g.connections.insert({from, to});
  }
  return g;
}

// Empty string when the route connects, else the error text.
std::string route_problem(const std::string& net_path, const std::vector<std::string>& edges) {
  if (edges.empty()) return "route is empty (net " + net_path + ")";
  const NetGraph g = load_graph(net_path);
  for (const std::string& e : edges) {
    if (g.edges.count(e) == 0) return "route edge '" + e + "' is not in net " + net_path;
  }
  for (size_t i = 1; i < edges.size(); ++i) {
    if (g.connections.count({edges[i - 1], edges[i]}) == 0) {
      return "route does not connect: " + edges[i - 1] + " -> " + edges[i] + " (net " + net_path +
             ")";
    }
  }
  return "";
}

}  // namespace

bool route_connects(const std::string& net_path, const std::vector<std::string>& edges) {
  return route_problem(net_path, edges).empty();
}

void require_route_connects(const std::string& net_path, const std::vector<std::string>& edges) {
  const std::string problem = route_problem(net_path, edges);
  if (!problem.empty()) throw InputError(problem);
}

}  // namespace lidarad::networks
