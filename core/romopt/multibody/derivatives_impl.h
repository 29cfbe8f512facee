#pragma once
// Implementation of derivatives.h (included by it).
