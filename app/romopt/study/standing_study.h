#pragma once
#include "romopt/study/study.h"

namespace romopt::study {
/// `standing`: for each requested pelvis height, the robot's standing pose by inverse
/// kinematics (feet flat, loop closures held), the constraint residuals it reaches, the centre
/// of mass, and the static joint torques and contact forces that hold it, against the torque
/// limits. Writes result.json, standing.csv and standing.png.
StudySpec standing_study();
}  // namespace romopt::study
