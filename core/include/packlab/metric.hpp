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

// How charts draw one y column of a series (PlotHints::y).
struct PlotLine {
    std::string column;
    std::string label;        // legend suffix after the run's label ("Poisson"); "" = none
    bool points = true;       // a marker per row
    bool line = false;        // joined by a line (a line without points on the right axis is dashed)
    bool right_axis = false;  // against the right-hand y axis (PlotHints::y2_label)
    // The column of one-standard-error (or -deviation) bars on the points; "" = COLUMN_sd, else
    // COLUMN_error, when the series has one. Bars are drawn on points only.
    std::string error;
};

// What a series' chart looks like, honoured by `packlab render plot`, the run report and the GUI,
// and written to results.json ("plot", docs/results.md), so results read back draw the same.
// Default-constructed = no hints: the generic drawing (the first column against every other
// column not ending in _error or _sd, as points, titled "metric: series").
struct PlotHints {
    std::string x;                      // the x column; "" = the first
    std::vector<PlotLine> y;            // empty = the generic choice of columns
    bool log_x = false, log_y = false;  // log10 axes (the right axis stays linear)
    std::string title;                  // "" = "metric: series"
    std::string x_label, y_label, y2_label;  // with units, e.g. "r / r_S"; "" = the column name
    // The series that stands for the metric where one chart per metric is drawn (the run
    // report, the GUI's Compare choices); none marked = the metric's first series.
    bool headline = false;
    bool empty() const {
        return x.empty() && y.empty() && !log_x && !log_y && title.empty() && x_label.empty() && y_label.empty() &&
               y2_label.empty() && !headline;
    }
};

struct ResultSeries {
    std::string name;                      // file name stem: DIR/<metric>_<name>.csv
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows; // rows[k][column]
    std::string doc;
    PlotHints plot;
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
