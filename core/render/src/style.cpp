// Colours: fixed palette and colour maps (anchor points interpolated linearly in RGB).
#include "packlab/render/style.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "packlab/error.hpp"

namespace packlab::render {

namespace {

struct Map {
    const char* name;
    std::vector<Rgb> anchors;  // equally spaced on [0, 1]
};

const std::vector<Map>& maps() {
    static const std::vector<Map> m = {
        {"viridis",
         {{0.267004, 0.004874, 0.329415}, {0.282623, 0.140926, 0.457517}, {0.253935, 0.265254, 0.529983},
          {0.206756, 0.371758, 0.553117}, {0.163625, 0.471133, 0.558148}, {0.127568, 0.566949, 0.550556},
          {0.134692, 0.658636, 0.517649}, {0.266941, 0.748751, 0.440573}, {0.477504, 0.821444, 0.318195},
          {0.741388, 0.873449, 0.149561}, {0.993248, 0.906157, 0.143936}}},
        {"plasma",
         {{0.050383, 0.029803, 0.527975}, {0.254627, 0.013882, 0.615419}, {0.417642, 0.000564, 0.658390},
          {0.562738, 0.051545, 0.641509}, {0.692840, 0.165141, 0.564522}, {0.798216, 0.280197, 0.469538},
          {0.881443, 0.392529, 0.383229}, {0.949217, 0.517763, 0.295662}, {0.988260, 0.652325, 0.211364},
          {0.988648, 0.809579, 0.145357}, {0.940015, 0.975158, 0.131326}}},
        {"coolwarm",
         {{0.229806, 0.298718, 0.753683}, {0.406839, 0.537716, 0.933879}, {0.602704, 0.731255, 0.999993},
          {0.788668, 0.844071, 0.939959}, {0.930676, 0.820192, 0.761205}, {0.967874, 0.657410, 0.537402},
          {0.887752, 0.413290, 0.324106}, {0.705673, 0.015556, 0.150233}}},
        {"gray", {{0.05, 0.05, 0.05}, {0.95, 0.95, 0.95}}},
    };
    return m;
}

}  // namespace

Rgb background_color() { return {1.0, 1.0, 1.0}; }
Rgb foreground_color() { return {0.1, 0.1, 0.1}; }

Rgb palette_color(int index) {
    static const Rgb palette[10] = {
        {0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157},
        {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498},
        {0.737, 0.741, 0.133}, {0.090, 0.745, 0.812},
    };
    const int n = 10;
    return palette[((index % n) + n) % n];
}

const std::vector<std::string>& colormap_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> v;
        for (const auto& m : maps()) v.emplace_back(m.name);
        return v;
    }();
    return names;
}

Rgb colormap_color(const std::string& colormap, double t) {
    for (const auto& m : maps()) {
        if (colormap != m.name) continue;
        if (!(t >= 0.0)) t = 0.0;  // NaN too
        t = std::min(t, 1.0);
        const double s = t * static_cast<double>(m.anchors.size() - 1);
        const std::size_t k = std::min(static_cast<std::size_t>(s), m.anchors.size() - 2);
        const double f = s - static_cast<double>(k);
        Rgb c;
        for (int i = 0; i < 3; ++i) c[i] = m.anchors[k][i] * (1.0 - f) + m.anchors[k + 1][i] * f;
        return c;
    }
    throw UserError(fmt::format("unknown colour map '{}': allowed {}", colormap, fmt::join(colormap_names(), ", ")));
}

}  // namespace packlab::render
