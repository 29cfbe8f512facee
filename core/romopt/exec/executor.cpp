#include "romopt/exec/executor.h"

#include <exception>

namespace romopt::exec {

JobResult run_job(const Job& job, const nlohmann::json& input) {
  JobResult r;
  try {
    r.output = job(input);
    r.ok = true;
  } catch (const std::exception& e) {
    r.error = std::string("the job threw: ") + e.what();
  } catch (...) {
    r.error = "the job threw a non-standard exception";
  }
  return r;
}

std::vector<std::uint8_t> encode(const nlohmann::json& j) { return nlohmann::json::to_cbor(j); }

nlohmann::json decode(const std::vector<std::uint8_t>& bytes) { return nlohmann::json::from_cbor(bytes); }

nlohmann::json result_to_json(const JobResult& r) {
  if (r.ok) return {{"ok", true}, {"output", r.output}};
  return {{"ok", false}, {"error", r.error}};
}

JobResult result_from_json(const nlohmann::json& j) {
  JobResult r;
  r.ok = j.at("ok").get<bool>();
  if (r.ok) r.output = j.at("output");
  else r.error = j.at("error").get<std::string>();
  return r;
}

}  // namespace romopt::exec
