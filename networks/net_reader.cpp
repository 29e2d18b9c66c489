// Reads the SUMO net an import produced: edges, lanes, connections, counts (networks/import_support.h).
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

namespace lidarad::networks::detail {

Polyline parse_shape(const char* text) {
  Polyline line;
  if (text == nullptr) return line;
  std::istringstream in(text);
  for (std::string pt; in >> pt;) {
    const auto comma = pt.find(',');
    if (comma == std::string::npos) continue;
    line.push_back({std::atof(pt.substr(0, comma).c_str()), std::atof(pt.c_str() + comma + 1)});
  }
  return line;
}

bool lane_allows_passenger(const tinyxml2::XMLElement* lane) {
  auto has = [](const char* list, const std::string& word) {
    std::istringstream in(list);
    for (std::string w; in >> w;) {
      if (w == word) return true;
    }
    return false;
  };
  if (const char* allow = lane->Attribute("allow")) {
    return has(allow, "passenger") || has(allow, "all");
  }
  if (const char* disallow = lane->Attribute("disallow")) {
    return !has(disallow, "passenger") && !has(disallow, "all");
  }
  return true;
}

Net parse_net(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw BackendError("cannot read the net netconvert wrote (" + path + "): " + doc.ErrorStr());
  }
  const auto* root = doc.FirstChildElement("net");
  if (root == nullptr) throw BackendError(path + ": no <net> element in netconvert's output");
  Net net;
  if (const auto* loc = root->FirstChildElement("location")) {
    const Polyline off = parse_shape(loc->Attribute("netOffset"));
    if (!off.empty()) net.net_offset = off[0];
  }
  std::unordered_map<std::string, double> internal_lane_length;
  std::unordered_map<std::string, Polyline> internal_lane_shape;
  std::unordered_map<std::string, std::string> internal_next;  // internal lane -> next piece
  for (const auto* e = root->FirstChildElement("edge"); e; e = e->NextSiblingElement("edge")) {
    const char* id = e->Attribute("id");
    const char* function = e->Attribute("function");
    if (id == nullptr) continue;
    if (function != nullptr && std::strcmp(function, "internal") == 0) {
      for (const auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
        if (const char* lid = l->Attribute("id")) {
          internal_lane_length[lid] = l->DoubleAttribute("length", 0.0);
          internal_lane_shape[lid] = parse_shape(l->Attribute("shape"));
        }
      }
      continue;
    }
    if (function != nullptr && std::strcmp(function, "normal") != 0) continue;
    NetEdge edge;
    edge.id = id;
    edge.from = e->Attribute("from") ? e->Attribute("from") : "";
    edge.to = e->Attribute("to") ? e->Attribute("to") : "";
    for (const auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
      if (edge.lanes.empty()) edge.length = l->DoubleAttribute("length", 0.0);
      edge.lanes.push_back(parse_shape(l->Attribute("shape")));
      edge.passenger = edge.passenger || lane_allows_passenger(l);
    }
    net.index[edge.id] = static_cast<int>(net.edges.size());
    net.edges.push_back(std::move(edge));
  }
  net.out.resize(net.edges.size());
  for (const auto* j = root->FirstChildElement("junction"); j;
       j = j->NextSiblingElement("junction")) {
    const char* type = j->Attribute("type");
    if (type == nullptr || std::strcmp(type, "internal") != 0) ++net.num_junctions;
  }
  for (const auto* r = root->FirstChildElement("roundabout"); r;
       r = r->NextSiblingElement("roundabout")) {
    ++net.num_roundabouts;
  }
  for (const auto* t = root->FirstChildElement("tlLogic"); t;
       t = t->NextSiblingElement("tlLogic")) {
    ++net.num_traffic_lights;
  }
  for (const auto* c = root->FirstChildElement("connection"); c;
       c = c->NextSiblingElement("connection")) {
    const char* from = c->Attribute("from");
    const char* via = c->Attribute("via");
    if (from != nullptr && from[0] == ':' && via != nullptr) {
      internal_next[std::string(from) + "_" + std::to_string(c->IntAttribute("fromLane", 0))] = via;
    }
  }
  net.edge_curvature.resize(net.edges.size());
  for (std::size_t e = 0; e < net.edges.size(); ++e) {
    const Polyline& lane0 = net.edges[e].lanes.empty() ? Polyline{} : net.edges[e].lanes[0];
    net.edge_curvature[e] = max_curvature({&lane0}, 0.0, polyline_length(lane0));
  }
  for (const auto* c = root->FirstChildElement("connection"); c;
       c = c->NextSiblingElement("connection")) {
    const char* from = c->Attribute("from");
    const char* to = c->Attribute("to");
    if (from == nullptr || to == nullptr) continue;
    const auto fi = net.index.find(from);
    const auto ti = net.index.find(to);
    if (fi == net.index.end() || ti == net.index.end()) continue;
    ++net.num_connections;
    const char* dir = c->Attribute("dir");
    if (dir != nullptr && (std::strcmp(dir, "t") == 0 || std::strcmp(dir, "T") == 0)) {
      continue;  // turnarounds are not used by routes
    }
    // the turn as driven: the from-lane, the chain of junction lanes, the to-lane
    const NetEdge& a = net.edges[fi->second];
    const NetEdge& b = net.edges[ti->second];
    const auto lane_of = [](const NetEdge& e, int i) -> const Polyline& {
      static const Polyline kNone;
      return i >= 0 && i < static_cast<int>(e.lanes.size()) ? e.lanes[i] : kNone;
    };
    const Polyline& in = lane_of(a, c->IntAttribute("fromLane", 0));
    const Polyline& out = lane_of(b, c->IntAttribute("toLane", 0));
    std::vector<const Polyline*> pieces{&in};
    double via = 0.0;
    const char* v = c->Attribute("via");
    for (std::string piece = v ? v : ""; !piece.empty() && pieces.size() < 8;) {
      const auto it = internal_lane_shape.find(piece);
      if (it == internal_lane_shape.end()) break;
      pieces.push_back(&it->second);
      via += internal_lane_length[piece];
      const auto next = internal_next.find(piece);
      piece = next == internal_next.end() ? std::string() : next->second;
    }
    pieces.push_back(&out);
    const double in_len = polyline_length(in);
    const double curvature =
        max_curvature(pieces, std::max(0.0, in_len - kBendWindow), in_len + via + kBendWindow);
    auto& links = net.out[fi->second];
    auto existing = std::find_if(links.begin(), links.end(),
                                 [&](const NetLink& l) { return l.to == ti->second; });
    const char* state = c->Attribute("state");
    const bool yields = state != nullptr && state[0] != '\0' && std::strchr("m=sw", state[0]) != nullptr;
    if (existing == links.end()) {
      links.push_back({ti->second, via, curvature, yields});
    } else {
      existing->yields = existing->yields && yields;
      if (curvature < existing->curvature) {
        existing->via_length = via;
        existing->curvature = curvature;
      }
    }
  }
  return net;
}

}  // namespace lidarad::networks::detail
