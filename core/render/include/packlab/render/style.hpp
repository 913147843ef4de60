// Colours shared by every packlab render pipeline: deterministic, no randomness.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace packlab::render {

using Rgb = std::array<double, 3>;  // each component in [0, 1]

// Background of slices, 3D views and charts (white).
Rgb background_color();
// Text, axes, scale bar and box outline colour (near black).
Rgb foreground_color();
// The fixed categorical palette (10 colours, Tableau 10 order), cycled: species s gets
// palette_color(s), curve group g of a chart gets palette_color(g).
Rgb palette_color(int index);
// The known continuous colour maps: "viridis", "plasma", "coolwarm", "gray".
const std::vector<std::string>& colormap_names();
// Colour of t in [0, 1] (clamped) on a known map; UserError naming the allowed maps otherwise.
Rgb colormap_color(const std::string& colormap, double t);

}  // namespace packlab::render
