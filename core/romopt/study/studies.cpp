#include "romopt/study/study.h"

#include "romopt/study/compare_bases_study.h"
#include "romopt/study/describe_study.h"
#include "romopt/study/evaluate_study.h"
#include "romopt/study/gait_library_study.h"
#include "romopt/study/model_optimization_study.h"
#include "romopt/study/simulate_study.h"
#include "romopt/study/standing_study.h"
#include "romopt/study/track_study.h"
#include "romopt/study/trajopt_study.h"
#include "romopt/study/vector_field_study.h"

namespace romopt::study {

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
  };
  return all;
}

const StudySpec* find_study(const std::string& name) {
  for (const auto& s : studies())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace romopt::study
