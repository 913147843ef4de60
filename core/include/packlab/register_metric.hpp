// For plugin authors: a metric is one class, registered in one line with its name written once.
//
//   class MyMetric : public packlab::Metric {
//   public:
//       static constexpr const char* name = "my_metric";        // the registered name
//       static constexpr const char* summary = "what it measures";  // `packlab describe metric`
//       static void parameters(packlab::Schema& schema);         // optional: its parameters
//       explicit MyMetric(const packlab::ParamSet& params);      // or MyMetric() without parameters
//       packlab::Result compute(const packlab::Frame& frame) const override;
//   };
//
// and then, in a plugin of that one metric,
//   PACKLAB_METRIC_PLUGIN(MyMetric, "my.plugin_id", "1.0.0", "one-line summary of the plugin")
// or, in a plugin's register function of several components,
//   packlab::register_metric<MyMetric>(registry);
// compute() may leave Result::metric empty: packlab fills in the registered name.
#pragma once
#include <memory>
#include <type_traits>
#include <utility>

#include "packlab/metric.hpp"
#include "packlab/plugin.hpp"
#include "packlab/registry.hpp"
#include "packlab/schema.hpp"

namespace packlab {

namespace register_metric_detail {

template <class T, class = void>
struct has_parameters : std::false_type {};
template <class T>
struct has_parameters<T, std::void_t<decltype(T::parameters(std::declval<Schema&>()))>> : std::true_type {};

}  // namespace register_metric_detail

// The schema of T: Schema(T::name, T::summary) with the parameters T::parameters adds, if any.
template <class T>
Schema metric_schema() {
    Schema schema(T::name, T::summary);
    if constexpr (register_metric_detail::has_parameters<T>::value) T::parameters(schema);
    return schema;
}

// Registers T under T::name: its schema (metric_schema<T>()) and a factory that builds T from
// the validated parameters (T(const ParamSet&)), or T() when T takes none.
template <class T>
void register_metric(Registry& registry) {
    static_assert(std::is_base_of_v<Metric, T>, "register_metric<T>: T must derive from packlab::Metric");
    static_assert(std::is_constructible_v<T, const ParamSet&> || std::is_default_constructible_v<T>,
                  "register_metric<T>: T needs a constructor T(const packlab::ParamSet&) or T()");
    registry.add_metric(T::name, metric_schema<T>(), [](const ParamSet& params) -> std::unique_ptr<Metric> {
        if constexpr (std::is_constructible_v<T, const ParamSet&>)
            return std::make_unique<T>(params);
        else
            return (void)params, std::make_unique<T>();
    });
}

}  // namespace packlab

// A plugin of one metric: PACKLAB_PLUGIN with a register function of register_metric<METRIC>.
#define PACKLAB_METRIC_PLUGIN(METRIC, ID, VERSION, SUMMARY)                                     \
    static void packlab_register_metric_plugin_(packlab::Registry& registry) {                 \
        packlab::register_metric<METRIC>(registry);                                             \
    }                                                                                           \
    PACKLAB_PLUGIN(ID, VERSION, SUMMARY, packlab_register_metric_plugin_)
