// Error types every library shares: bad user input and failures of external programs.
#pragma once

#include <stdexcept>
#include <string>

namespace lidarad {

/// Bad user input: a file, option or value that the user must fix. The message names the file and
/// line where there is one, and says what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failure of an external component (SUMO, netconvert) at run time; the message names it.
class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "file:line: what" (line omitted when <= 0), the prefix every InputError message uses.
std::string at_location(const std::string& file, int line, const std::string& what);

}  // namespace lidarad
