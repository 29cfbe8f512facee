#pragma once
#include "romopt/study/study.h"

namespace romopt::study {
/// `describe`: creates every plugin the experiment names and writes what each one is (name,
/// kind, version, file, options in force) to result.json. The smallest end-to-end check that
/// plugins load by name from an experiment.
StudySpec describe_study();
}  // namespace romopt::study
