#pragma once
// Implementation of constraints.h (included by it).
