#include "networks/importers.h"
#include <gtest/gtest.h>
#include <iostream>
TEST(Smoke, Run) {
  lidarad::networks::ImportOptions o; o.out_dir = "/tmp/imp/out"; o.keep_intermediate = true;
  for (auto r : {lidarad::networks::import_osm(std::string(LIDARAD_SHARED_DATA_DIR) + "/osm/monaco_place_darmes_roundabout.osm", o),
                 lidarad::networks::import_opendrive(std::string(LIDARAD_SHARED_DATA_DIR) + "/opendrive/smarts_od_newmarket.xodr", o),
                 lidarad::networks::import_scenarionet(std::string(LIDARAD_SHARED_DATA_DIR) + "/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl", o)[0]}) {
    std::cout << r.name << " e " << r.num_edges << " j " << r.num_junctions << " rb " << r.num_roundabouts << " route " << r.route_edges.size() << " " << r.route_length_m << " m, t " << r.import_seconds << " warn " << r.netconvert_warnings << "\n";
    for (auto& n : r.notes) std::cout << "  " << n << "\n";
  }
}
