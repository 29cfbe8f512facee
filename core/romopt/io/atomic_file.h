#pragma once
// Atomic writes: write to a temporary file in the same folder, flush, then rename over the
// target, so a reader (or a killed run) never sees a half-written file.
#include <nlohmann/json.hpp>
#include <string>

namespace romopt::io {

void write_file_atomic(const std::string& path, const std::string& content);
void write_json_atomic(const std::string& path, const nlohmann::json& j, int indent = 2);

}  // namespace romopt::io
