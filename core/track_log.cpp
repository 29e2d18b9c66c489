#include "core/track_log.h"

#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace lidarad {

using Json = nlohmann::json;

const Track* TrackLog::find(const std::string& id) const {
  for (const Track& t : tracks) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

const Track& TrackLog::sdc() const {
  const Track* t = find(sdc_id);
  if (t == nullptr) throw InputError("tracks: no track with the sdc_id '" + sdc_id + "'");
  return *t;
}

TrackLog load_track_log(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(at_location(path, 0, "no such tracks file"));
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception& e) {
    throw InputError(at_location(path, 0, std::string("not a JSON tracks file: ") + e.what()));
  }
  TrackLog log;
  try {
    log.dt = j.at("dt").get<double>();
    // an integer JSON number in int's range (get<int> of 1e57 would be undefined behaviour)
    const Json& num_steps = j.at("num_steps");
    if (!num_steps.is_number_integer() || num_steps.get<long long>() < 0 ||
        num_steps.get<long long>() > std::numeric_limits<int>::max()) {
      throw InputError(at_location(path, 0, "num_steps: expected an integer >= 0, got " + num_steps.dump()));
    }
    log.num_steps = num_steps.get<int>();
    log.sdc_id = j.at("sdc_id").get<std::string>();
    const auto n = static_cast<std::size_t>(log.num_steps);
    for (const Json& t : j.at("tracks")) {
      Track tr;
      tr.id = t.at("id").get<std::string>();
      tr.type = t.at("type").get<std::string>();
      tr.length = t.at("length").get<double>();
      tr.width = t.at("width").get<double>();
      tr.valid = t.at("valid").get<std::vector<bool>>();
      tr.x = t.at("x").get<std::vector<double>>();
      tr.y = t.at("y").get<std::vector<double>>();
      tr.heading = t.at("heading").get<std::vector<double>>();
      tr.vx = t.at("vx").get<std::vector<double>>();
      tr.vy = t.at("vy").get<std::vector<double>>();
      if (tr.valid.size() != n || tr.x.size() != n || tr.y.size() != n ||
          tr.heading.size() != n || tr.vx.size() != n || tr.vy.size() != n) {
        throw InputError(at_location(path, 0, "track '" + tr.id + "': expected arrays valid, x, "
                                              "y, heading, vx, vy of num_steps = " +
                                              std::to_string(n) + " entries"));
      }
      log.tracks.push_back(std::move(tr));
    }
  } catch (const Json::exception& e) {
    throw InputError(at_location(path, 0, std::string("bad tracks file (expected dt, num_steps, "
                                                      "sdc_id, tracks[]): ") + e.what()));
  }
  if (!(log.dt > 0.0)) throw InputError(at_location(path, 0, "dt: expected > 0 s"));
  if (log.find(log.sdc_id) == nullptr) {
    throw InputError(at_location(path, 0, "no track with the sdc_id '" + log.sdc_id + "'"));
  }
  return log;
}


}  // namespace lidarad
