// SUMO plain XML (nodes, edges with roundabouts, connections) of a generated map.
// Format: SUMO's Networks/PlainXML page (netconvert input), right-hand traffic.
#pragma once

#include <string>

#include "networks/block_generator.h"

namespace lidarad::networks {

/// The plain-XML documents of one map, as text (deterministic: same map -> same bytes).
struct PlainXml {
  std::string nodes;        ///< .nod.xml: one <node> per Node (type priority where >= 3 roads meet)
  std::string edges;        ///< .edg.xml: both directions of every Road, plus <roundabout> elements
  std::string connections;  ///< .con.xml: explicit lane connections; empty when none are needed
};

/// Paths of the files write_plain_xml wrote.
struct PlainXmlPaths {
  std::string nodes;
  std::string edges;
  std::string connections;  ///< empty when PlainXml::connections is empty (no file written)
};

/// Builds the plain XML of `map`. Coordinates are written in metres with 3 decimals.
PlainXml to_plain_xml(const GeneratedMap& map);

/// Writes `xml` as <dir>/<stem>.nod.xml, .edg.xml and (if non-empty) .con.xml.
/// Throws lidarad::BackendError when a file cannot be written.
PlainXmlPaths write_plain_xml(const PlainXml& xml, const std::string& dir, const std::string& stem);

}  // namespace lidarad::networks
