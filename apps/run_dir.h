// Run directories: runs/<name>/ with config.yaml, metrics.jsonl, episodes.csv, summary.json.
#pragma once

#include <string>

namespace lidarad::apps {

/// Writes `content` to `path` atomically (temporary file + rename), creating parent folders.
void write_text_atomically(const std::string& path, const std::string& content);

}  // namespace lidarad::apps
