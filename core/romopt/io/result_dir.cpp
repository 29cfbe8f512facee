#include "romopt/io/result_dir.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>

#include "romopt/io/atomic_file.h"

namespace fs = std::filesystem;

namespace romopt::io {

ResultDir::ResultDir(std::string out) : out_(std::move(out)) {
  while (out_.size() > 1 && out_.back() == '/') out_.pop_back();
  fs::path target = fs::absolute(out_);
  fs::create_directories(target.parent_path());
  std::string tmpl = target.string() + ".partial-XXXXXX";
  if (!mkdtemp(tmpl.data()))
    throw std::runtime_error(out_ + ": cannot create a temporary result folder beside it");
  work_ = tmpl;
}

ResultDir::~ResultDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(work_, ec);
  }
}

void ResultDir::write_text(const std::string& name, const std::string& content) const {
  write_file_atomic(path(name), content);
}

void ResultDir::write_json(const std::string& name, const nlohmann::json& j) const {
  write_json_atomic(path(name), j);
}

void ResultDir::commit() {
  fs::path target = fs::absolute(out_);
  std::error_code ec;
  std::string old;
  if (fs::exists(target, ec)) {
    old = target.string() + ".old-" + std::to_string(::getpid());
    fs::rename(target, old);
  }
  fs::rename(work_, target);
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace romopt::io
