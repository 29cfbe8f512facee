// AD-based kinematic and constraint derivatives (see derivatives.h).
#include "romopt/multibody/derivatives.h"
