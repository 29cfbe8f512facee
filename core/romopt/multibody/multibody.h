#pragma once
// romopt::multibody — everything: model, data, kinematics, dynamics, constraints, derivatives.
#include "romopt/multibody/constraints.h"
#include "romopt/multibody/data.h"
#include "romopt/multibody/derivatives.h"
#include "romopt/multibody/dynamics.h"
#include "romopt/multibody/kinematics.h"
#include "romopt/multibody/model.h"
