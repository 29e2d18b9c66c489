// The netconvert importers: OpenStreetMap and OpenDRIVE (networks/importers.h).
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

#include <nlohmann/json.hpp>
#include <tinyxml2.h>

#include "core/error.h"
#include "networks/import_support.h"

namespace lidarad::networks {

using namespace detail;

namespace {

// ---------------------------------------------------------------------------------------------
// OSM / OpenDRIVE.

/// Fillets the polyline kinks of netconvert's edge geometries (plain edge file `plain_edges`,
/// written beside `raw_net`): the edges that change are patched into raw_net by a second
/// netconvert run that writes out_net; with nothing to change raw_net is copied. Returns the
/// number of vertices replaced by arcs; adds netconvert's warnings to *warnings.
int smooth_edge_geometry(const fs::path& raw_net, const std::string& plain_edges,
                         const std::string& out_net, double min_turn, const std::string& input,
                         const fs::path& work, int* warnings) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(plain_edges.c_str()) != tinyxml2::XML_SUCCESS) {
    throw BackendError("cannot read the plain edges netconvert wrote (" + plain_edges +
                       "): " + doc.ErrorStr());
  }
  const auto* root = doc.FirstChildElement("edges");
  if (root == nullptr) throw BackendError(plain_edges + ": no <edges> element");
  int replaced = 0;
  std::ostringstream patch;
  patch << "<edges>\n";
  for (const auto* e = root->FirstChildElement("edge"); e; e = e->NextSiblingElement("edge")) {
    const char* id = e->Attribute("id");
    const char* shape = e->Attribute("shape");
    if (id == nullptr || shape == nullptr) continue;
    int here = 0;
    const Polyline smooth = fillet_corners(parse_shape(shape), min_turn, &here);
    if (here == 0) continue;
    replaced += here;
    patch << "  <edge id=\"" << xml_escape(id) << "\" shape=\"";
    for (std::size_t i = 0; i < smooth.size(); ++i) {
      patch << (i ? " " : "") << fmt(smooth[i].x, 3) << "," << fmt(smooth[i].y, 3);
    }
    patch << "\"/>\n";
  }
  patch << "</edges>\n";
  if (replaced == 0) {
    fs::copy_file(raw_net, out_net, fs::copy_options::overwrite_existing);
    return 0;
  }
  const fs::path patch_file = work / "smoothed.edg.xml";
  write_text(patch_file, patch.str());
  *warnings += run_netconvert({"--sumo-net-file", raw_net.string(), "--edge-files",
                               patch_file.string(), "--offset.disable-normalization",
                               "--output-file", out_net},
                              input, work / "netconvert_smooth.log");
  return replaced;
}

ImportResult import_with_netconvert(const std::string& input, const std::string& kind,
                                    const ImportOptions& o,
                                    const std::function<std::vector<std::string>(
                                        const fs::path& work)>& input_args) {
  const auto t0 = std::chrono::steady_clock::now();
  check_common_options(o);
  check_input_file(input, kind);
  const std::string name = o.name.empty() ? sanitize_name(fs::path(input).stem().string()) : o.name;
  check_name(name);
  OutputFolder out(o);
  WorkDir work(o, name);
  ImportResult r;
  r.name = name;
  r.net_file = (fs::path(o.out_dir) / (name + ".net.xml")).string();
  r.scenario_file = (fs::path(o.out_dir) / (name + ".yaml")).string();
  std::vector<std::string> args = input_args(work.path());
  args.insert(args.end(), {"--default.junctions.radius", fmt(o.junction_corner_radius_m, 2)});
  if (std::find(args.begin(), args.end(), "--lefthand") != args.end()) {
    r.notes.push_back("left-hand traffic (netconvert --lefthand)");
  }
  const bool smooth = o.smooth_min_turn_deg > 0.0;
  const fs::path raw_net = work.path() / "raw.net.xml";
  const fs::path plain = work.path() / "plain";
  if (smooth) {
    args.insert(args.end(), {"--output-file", raw_net.string(), "--plain-output-prefix",
                             plain.string()});
  } else {
    args.insert(args.end(), {"--output-file", r.net_file});
  }
  r.netconvert_warnings = run_netconvert(args, input, work.path() / "netconvert.log");
  if (smooth) {
    r.smoothed_vertices = smooth_edge_geometry(raw_net, plain.string() + ".edg.xml", r.net_file,
                                               o.smooth_min_turn_deg * kPi / 180.0, input,
                                               work.path(), &r.netconvert_warnings);
    if (r.smoothed_vertices > 0) {
      r.notes.push_back(std::to_string(r.smoothed_vertices) +
                        " polyline vertices turning by more than " +
                        fmt(o.smooth_min_turn_deg, 1) + " deg replaced by circular arcs");
    }
  }
  Net net = parse_net(r.net_file);
  fill_net_counts(net, r);
  if (o.min_turn_radius_m > 0.0) net.max_route_curvature = 1.0 / o.min_turn_radius_m;
  net.min_route_edge_length = o.min_route_edge_length_m;
  const double dt = 0.1;  // s per env step
  const double budget = o.route_fit == RouteFit::kRouteFitsHorizon
                            ? o.horizon_steps * dt * o.planning_speed_mps
                            : std::numeric_limits<double>::infinity();
  const Route route = o.from_edge.empty() ? longest_route(net, o.route_sample_sources, budget, o.min_end_edge_length_m,
                                                                  o.yield_turn_penalty_m)
                                          : user_route(net, o, r.net_file);
  if (route.edges.empty()) {
    throw InputError(at_location(input, 0, "the imported net has no drivable (passenger) edge"));
  }
  r.route_edges = route_ids(net, route);
  r.route_length_m = route.length;
  const double first_len = net.edges[route.edges.front()].length;
  const double spawn = std::min(o.spawn_position_m, 0.5 * first_len);
  const int needed =
      std::max(1, static_cast<int>(std::ceil((route.length - spawn) / o.planning_speed_mps / dt)));
  r.horizon_steps = o.route_fit == RouteFit::kRouteFitsHorizon ? std::max(o.horizon_steps, needed)
                                                               : needed;
  if (o.route_fit == RouteFit::kRouteFitsHorizon && needed > o.horizon_steps) {
    r.notes.push_back("the route (" + fmt(route.length, 0) + " m) needs " +
                      std::to_string(needed) + " steps at " + fmt(o.planning_speed_mps, 1) +
                      " m/s: horizon raised from " + std::to_string(o.horizon_steps));
  }
  std::ostringstream y;
  y << "name: " << name << "\n"
    << "description: " << yaml_quote(kind + " import of " + fs::path(input).filename().string() +
                                     ": " + std::to_string(r.num_edges) + " edges, route " +
                                     fmt(r.route_length_m, 0) + " m")
    << "\n"
    << "map:\n  net: " << yaml_quote(name + ".net.xml") << "\n"
    << "route:\n  edges: " << yaml_edge_list(r.route_edges) << "\n"
    << "ego:\n  spawn_lane: random\n  spawn_position: " << fmt(spawn, 2)
    << "\n  initial_speed: 0.0\n"
    << "task:\n  horizon: " << r.horizon_steps << "\n"
    << kEvalSeedsYaml;
  write_text(r.scenario_file, y.str());
  r.import_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.commit();
  return r;
}


/// OpenDRIVE's traffic rule: true when some road says rule="LHT" and none says "RHT" (roads
/// without the attribute, OpenDRIVE < 1.5, are right-hand traffic by the standard).
bool opendrive_left_hand(const std::string& xodr_text) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xodr_text.c_str()) != tinyxml2::XML_SUCCESS) return false;
  const auto* root = doc.FirstChildElement("OpenDRIVE");
  if (root == nullptr) return false;
  bool left = false;
  for (const auto* r = root->FirstChildElement("road"); r; r = r->NextSiblingElement("road")) {
    const char* rule = r->Attribute("rule");
    if (rule == nullptr) continue;
    if (std::strcmp(rule, "RHT") == 0) return false;
    left = left || std::strcmp(rule, "LHT") == 0;
  }
  return left;
}

}  // namespace

ImportResult import_osm(const std::string& osm_file, const ImportOptions& options) {
  check_input_file(osm_file, "OpenStreetMap");
  check_xml_input(osm_file, "OpenStreetMap", "osm");
  return import_with_netconvert(osm_file, "OpenStreetMap", options, [&](const fs::path& work) {
    // netconvert reads a comma-separated list of files: a name with a comma goes in as a copy
    std::string input = osm_file;
    if (osm_file.find(',') != std::string::npos) {
      input = (work / "input.osm").string();
      fs::copy_file(osm_file, input, fs::copy_options::overwrite_existing);
    }
    std::vector<std::string> args{
        "--osm-files", input, "--geometry.remove", "--ramps.guess", "--junctions.join",
        "--roundabouts.guess", "--tls.guess-signals", "--tls.discard-simple", "--tls.join",
        "--keep-edges.by-vclass", "passenger", "--remove-edges.isolated"};
    // OSM data does not say which side traffic keeps to: right unless the options say left.
    if (options.traffic_side == TrafficSide::kLeft) args.push_back("--lefthand");
    return args;
  });
}

ImportResult import_opendrive(const std::string& xodr_file, const ImportOptions& options) {
  check_input_file(xodr_file, "OpenDRIVE");
  check_xml_input(xodr_file, "OpenDRIVE", "OpenDRIVE");
  return import_with_netconvert(xodr_file, "OpenDRIVE", options, [&](const fs::path& work) {
    // Coordinates are local: the file's <geoReference> is dropped (a copy without it is
    // converted), so the net carries no geo-projection.
    std::string text = read_text(xodr_file);
    const auto begin = text.find("<geoReference");
    if (begin != std::string::npos) {
      const auto close = text.find("</geoReference>", begin);
      const auto self_close = text.find("/>", begin);
      const auto tag_end = text.find('>', begin);
      std::size_t end = std::string::npos;
      if (self_close != std::string::npos && self_close + 1 == tag_end) {
        end = tag_end + 1;
      } else if (close != std::string::npos) {
        end = close + std::strlen("</geoReference>");
      }
      if (end != std::string::npos) text.erase(begin, end - begin);
    }
    const fs::path local = work / "local.xodr";
    write_text(local, text);
    std::vector<std::string> args{"--opendrive-files", local.string(), "--keep-edges.by-vclass",
                                  "passenger", "--remove-edges.isolated"};
    const bool left = options.traffic_side == TrafficSide::kLeft ||
                      (options.traffic_side == TrafficSide::kAuto && opendrive_left_hand(text));
    if (left) args.push_back("--lefthand");
    return args;
  });
}

}  // namespace lidarad::networks
