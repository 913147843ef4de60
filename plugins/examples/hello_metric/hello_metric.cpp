// hello_metric: a complete, copyable packlab metric. It measures the particles' radii in units of
// r_S (Frame::reference_radius): their mean with its standard error, and a histogram as a series.
//   packlab --plugin build/hello_metric.packlab.so analyze PACKING --metric hello_radius \
//       --set hello_radius.bins=20 -o out
#include <algorithm>
#include <cmath>
#include <memory>

#include "packlab/error.hpp"
#include "packlab/frame_units.hpp"
#include "packlab/metric.hpp"
#include "packlab/register_metric.hpp"

namespace {

// One class: its name (written once), summary and parameters are what register_metric reads.
class HelloRadius : public packlab::Metric {
public:
    static constexpr const char* name = "hello_radius";
    static constexpr const char* summary = "mean particle radius (r_S) and a histogram of the radii";
    static void parameters(packlab::Schema& schema) {
        schema.add(packlab::integer_param("bins", 10, "histogram bins", 1, 10000));
    }
    // Built from the validated parameters (defaults filled in, --set and [[metric]] applied).
    explicit HelloRadius(const packlab::ParamSet& p) : m_bins(p.integer("bins")) {}

    // compute() may run on any thread and must not change the metric: keep state in locals.
    packlab::Result compute(const packlab::Frame& frame) const override {
        // SI in, r_S out: FrameUnits refuses an r_S that is no length, naming the metric.
        const packlab::FrameUnits units(frame, name);
        const std::size_t n = frame.size();
        if (n < 2) throw packlab::UserError("hello_radius needs at least 2 particles for a standard error");
        double sum = 0.0, lo = frame.radius[0], hi = frame.radius[0];
        for (double r : frame.radius) {
            sum += r;
            lo = std::min(lo, r);
            hi = std::max(hi, r);
        }
        const double mean = sum / static_cast<double>(n);
        double var = 0.0;
        for (double r : frame.radius) var += (r - mean) * (r - mean);
        var /= static_cast<double>(n - 1);

        packlab::Result result;
        result.metric = name;  // the registered name (packlab checks it; empty = filled in)
        result.scalars.push_back({"mean_radius", units.to_r_s(mean), units.to_r_s(std::sqrt(var / static_cast<double>(n))), "r_S",
                                  "mean particle radius; error: standard error of the mean"});
        result.scalars.push_back({"particles", static_cast<double>(n), 0.0, "1", "particles measured (exact)"});

        // A series is a table: every row has one value per column (packlab refuses ragged rows).
        packlab::ResultSeries histogram{"histogram", {"r_over_rS", "count"}, {}, "radii in equal bins, by bin centre", {}};
        const double width = hi > lo ? (hi - lo) / static_cast<double>(m_bins) : 1.0;
        std::vector<double> counts(static_cast<std::size_t>(m_bins), 0.0);
        for (double r : frame.radius) {
            const auto k = std::min<std::size_t>(static_cast<std::size_t>((r - lo) / width), counts.size() - 1);
            counts[k] += 1.0;
        }
        for (std::size_t k = 0; k < counts.size(); ++k)
            histogram.rows.push_back({units.to_r_s(lo + (static_cast<double>(k) + 0.5) * width), counts[k]});
        result.series.push_back(std::move(histogram));
        if (hi == lo) result.warnings.push_back("all radii are equal: the histogram has one filled bin");
        return result;
    }

private:
    std::int64_t m_bins;
};

}  // namespace

// The whole plugin: one metric. (A plugin of several components calls
// packlab::register_metric<T>(registry) for each in its PACKLAB_PLUGIN register function.)
PACKLAB_METRIC_PLUGIN(HelloRadius, "example.hello_metric", "1.0.0", "example metric: particle radii")
