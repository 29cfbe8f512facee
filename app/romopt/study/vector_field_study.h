#pragma once
#include <string>

#include "romopt/experiment/experiment.h"
#include "romopt/study/study.h"

namespace romopt::study {
/// `vector_field`: the ROM dynamics g(y, ẏ) sampled on x–z grids of the ROM coordinates at
/// chosen values of y (paper Figs. 10–11), beside a second ROM (default: the LIP's closed form
/// g·(x/z, y/z, 0)) and their difference. For a ROM whose y is the CoM relative to the stance
/// foot the plotted coordinates are y[0], y[1], y[2]; others name them by index. Writes
/// result.json (romopt.vector_field/1), vector_field.csv, vector_field.png and
/// vector_field_magnitude.png. See docs/evaluation_bases.md.
StudySpec vector_field_study();

namespace internal {
/// A ROM file path as an experiment names it: as given (relative to the working directory) if
/// it exists, else relative to the experiment file's folder; InputError naming `where` if neither.
std::string resolve_rom_path(const std::string& name, const experiment::Experiment& exp, const std::string& where);
}  // namespace internal
}  // namespace romopt::study
