#include "core/error.h"

namespace lidarad {

std::string at_location(const std::string& file, int line, const std::string& what) {
  if (line > 0) return file + ":" + std::to_string(line) + ": " + what;
  return file + ": " + what;
}

}  // namespace lidarad
