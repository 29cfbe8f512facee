#include "romopt/study/study.h"

#include <cassert>
#include <cctype>

#include "romopt/common/error.h"
#include "romopt/exec/executor.h"
#include "romopt/study/create_executor.h"

#include "romopt/study/compare_bases_study.h"
#include "romopt/study/describe_study.h"
#include "romopt/study/evaluate_study.h"
#include "romopt/study/gait_library_study.h"
#include "romopt/study/model_optimization_study.h"
#include "romopt/study/push_recovery_study.h"
#include "romopt/study/simulate_study.h"
#include "romopt/study/standing_study.h"
#include "romopt/study/track_study.h"
#include "romopt/study/trajopt_study.h"
#include "romopt/study/vector_field_study.h"

namespace romopt::study {

std::string folder_name(const std::string& label) {
  std::string s;
  for (char c : label) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s.empty() ? "run" : s;
}

const std::vector<StudySpec>& studies() {
  static const std::vector<StudySpec> all = {
      describe_study(),
      standing_study(),
      trajopt_study(),
      model_optimization_study(),
      simulate_study(),
      track_study(),
      vector_field_study(),
      compare_bases_study(),
      evaluate_study(),
      gait_library_study(),
      push_recovery_study(),
  };
  return all;
}

const StudySpec* find_study(const std::string& name) {
  for (const auto& s : studies())
    if (s.name == name) return &s;
  return nullptr;
}

namespace {
const experiment::StudySchemas& schemas() {
  static const experiment::StudySchemas all = [] {
    experiment::StudySchemas s;
    for (const StudySpec& spec : studies()) s.push_back(&spec);
    return s;
  }();
  return all;
}
}  // namespace

experiment::Experiment parse_experiment(const std::string& text, const std::string& file,
                                        plugin::Registry& registry) {
  return experiment::parse_experiment(text, file, schemas(), registry);
}

experiment::Experiment load_experiment(const std::string& path, plugin::Registry& registry) {
  return experiment::load_experiment(path, schemas(), registry);
}

const StudySpec& check_experiment(const experiment::Experiment& exp) {
  const StudySpec* spec = find_study(exp.study);
  if (!spec) throw InputError(exp.file + ":/study", "unknown study '" + exp.study + "'");
  assert(spec->check && "every study declares its check");
  spec->check(exp);
  return *spec;
}

RunStart start_run(const experiment::Experiment& exp) {
  RunStart r;
  r.spec = &check_experiment(exp);
  for (const auto& sec : r.spec->sections)
    if (sec.kind == exec::Executor::kKind) r.executor = create_executor(exp);
  return r;
}

}  // namespace romopt::study
