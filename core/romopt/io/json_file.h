#pragma once
// Reading JSON files with errors a person can act on: a missing file names the file, malformed
// JSON names the file, line and column.
#include <nlohmann/json.hpp>
#include <string>

namespace romopt::io {

/// Reads a whole text file; throws InputError("<path>: cannot read ...") if it cannot.
std::string read_text_file(const std::string& path);

/// Parses JSON text; `source` names it in errors ("exp.json:3:14: syntax error ...").
nlohmann::json parse_json(const std::string& text, const std::string& source);

/// read_text_file + parse_json.
nlohmann::json read_json_file(const std::string& path);

/// The 1-based line and column of a byte offset (1-based, as nlohmann's parse_error::byte).
std::pair<int, int> line_column(const std::string& text, std::size_t byte);

}  // namespace romopt::io
