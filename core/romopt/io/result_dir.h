#pragma once
// A result directory, the unit of output of a study: result.json, CSV tables, plots and the
// exact experiment that produced it. It is assembled in a temporary sibling folder
// (<out>.partial-XXXXXX) and moved into place by commit(), so a killed run never leaves a
// half-written result; an earlier result at <out> is replaced only at that moment.
#include <nlohmann/json.hpp>
#include <string>

namespace romopt::io {

class ResultDir {
 public:
  /// Starts assembling the result for final path `out`.
  explicit ResultDir(std::string out);
  /// Removes the temporary folder if commit() was never called.
  ~ResultDir();
  ResultDir(const ResultDir&) = delete;
  ResultDir& operator=(const ResultDir&) = delete;

  /// The folder to write into now (the temporary one until commit()).
  const std::string& dir() const { return work_; }
  /// The final location.
  const std::string& out() const { return out_; }
  std::string path(const std::string& name) const { return work_ + "/" + name; }

  void write_text(const std::string& name, const std::string& content) const;
  void write_json(const std::string& name, const nlohmann::json& j) const;

  /// Moves the folder into place (atomic rename; an existing result is replaced).
  void commit();

 private:
  std::string out_;
  std::string work_;
  bool committed_ = false;
};

}  // namespace romopt::io
