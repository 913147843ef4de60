// The metric plugins' name for the core's nonlinear least squares (packlab/least_squares.hpp):
// one implementation, in packlab_core, shared with the study's fits.
#pragma once
#include "packlab/least_squares.hpp"

namespace packlab::metrics {
using packlab::fit_least_squares;
using packlab::LeastSquaresFit;
using packlab::Model;
}  // namespace packlab::metrics
