// qc::ref: the multiprecision reference, every op family (see reference/README.md).
#pragma once

#include "qc/ref/algebra.hpp"
#include "qc/ref/axis_angle.hpp"
#include "qc/ref/euler.hpp"
#include "qc/ref/interpolate.hpp"
#include "qc/ref/matrix.hpp"
#include "qc/ref/real.hpp"
#include "qc/ref/rotate.hpp"
#include "qc/ref/round.hpp"
#include "qc/ref/vectors.hpp"
