// Degree-of-heterogeneity metrics: construct with parameters, compute(frame), read a
// self-describing Result. Metrics never mutate what they measure.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "packlab/packing.hpp"
#include "packlab/schema.hpp"

namespace packlab {

// An immutable snapshot of a periodic packing in SI units (metres), the input of every metric.
struct Frame {
    double box_edge = 0;
    std::vector<double> x, y, z, radius;   // centres wrapped into [0, box_edge)
    std::vector<int> species;
    std::vector<std::int64_t> id;
    std::vector<std::string> species_names;
    double reference_radius = 0;           // r_S: mean radius of species 0, the unit of r / r_S and d_S
    std::size_t size() const { return x.size(); }
};

// Wraps the centres into the box and computes the reference radius. UserError for an empty or
// degenerate packing.
Frame frame_from_packing(const Packing& packing);

struct ResultScalar {
    std::string name;
    double value = 0;
    double error = 0;   // one standard error; 0 = exact or not estimated (say which in doc)
    std::string unit;   // "1" for dimensionless, "m", "r_S", ...
    std::string doc;
};

struct ResultSeries {
    std::string name;                      // file name stem: DIR/<metric>_<name>.csv
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows; // rows[k][column]
    std::string doc;
};

struct ResultFit {
    std::string name;        // e.g. "erfc"
    std::string series;      // the series it was fitted to
    std::string x_column, y_column;
    std::string model;       // the formula, e.g. "1 - erf((x - b) / (a sqrt 2))"
    std::vector<std::string> parameter_names;
    std::vector<double> parameters, errors;
    double r2 = 0;
    // The fitted curve sampled on the series' x values, for plots.
    std::vector<double> curve;
};

struct Result {
    std::string metric;
    std::vector<ResultScalar> scalars;
    std::vector<ResultSeries> series;
    std::vector<ResultFit> fits;
    std::vector<std::string> warnings;
    const ResultScalar* scalar(const std::string& name) const;
};

class Metric {
public:
    virtual ~Metric() = default;
    // Throws UserError for parameters that do not fit the frame and NumericalError when the
    // computation degenerates (e.g. a fit on no data): never returns NaN silently.
    virtual Result compute(const Frame& frame) const = 0;
};

}  // namespace packlab
