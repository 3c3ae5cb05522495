// quatcheck's production library: header-only, namespace qc, float and double.
#pragma once

#include "qc/types.hpp"
#include "qc/algebra.hpp"
#include "qc/rotate.hpp"
#include "qc/matrix.hpp"
#include "qc/axis_angle.hpp"
#include "qc/batch.hpp"
#include "qc/euler.hpp"
#include "qc/interpolate.hpp"
#include "qc/vectors.hpp"
