// Helpers shared by the render pipelines (not installed).
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "packlab/metric.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/render/style.hpp"

class vtkActor;
class vtkCellArray;
class vtkFloatArray;
class vtkPoints;
class vtkRenderer;
class vtkLookupTable;
class vtkScalarBarActor;
class vtkTextProperty;
class vtkUnsignedCharArray;

namespace packlab::render::detail {

// Validates color_by / values / colormap against the frame (UserError with `what` in front).
void check_coloring(const std::string& what, const Frame& frame, const std::string& color_by,
                    const std::vector<double>& values, const std::string& colormap);
// [min, max] of the finite values, widened when they coincide; {0, 1} when none is finite.
std::pair<double, double> value_range(const std::vector<double>& values);
// Colour of particle i (species palette or the colour map over [lo, hi]).
Rgb particle_color(const Frame& frame, std::size_t i, const std::string& color_by, const std::vector<double>& values,
                   const std::string& colormap, double lo, double hi);
// 256-entry lookup table of a colour map over [lo, hi].
vtkSmartPointer<vtkLookupTable> make_lut(const std::string& colormap, double lo, double hi);
// The colour bar's map and labels for `values` over [lo, hi] (value_range's): integer values
// spanning at most 20 get one colour per value, each labelled (contacts); a single value (all
// particles alike, e.g. monodisperse radii) gets one colour and one label; anything else the
// continuous map with 5 labels. Pure data, so the VTK bar and the vector slice draw the same one.
struct ColorBarScale {
    std::vector<Rgb> table;          // colours, from table_lo (first) to table_hi (last)
    double table_lo = 0.0, table_hi = 1.0;
    std::vector<double> labels;      // the labelled values; empty: 5 evenly spaced over [table_lo, table_hi]
    std::string label_format;        // printf format of a label
};
ColorBarScale color_bar_scale(const std::string& colormap, const std::vector<double>& values, double lo, double hi);
// color_bar_scale applied to VTK's scalar bar.
void set_color_bar_scale(vtkScalarBarActor* bar, const std::string& colormap, const std::vector<double>& values,
                         double lo, double hi);
// The text of a colour-bar label as VTK's printf formats it, without padding.
std::string format_color_bar_label(const std::string& format, double value);
// The distinct species present, ascending.
std::vector<int> species_present(const Frame& frame);
std::string species_name(const Frame& frame, int s);
// Plain text style: Arial, foreground colour, no shadow.
void style_text(vtkTextProperty* p, int font_size, bool bold = false);
// Imposter spheres (vtkOpenGLSphereMapper): one vertex per point, radii as a FLOAT array (a double
// array gives garbage radii, RENDERING.md), colours as direct RGB scalars. Lighting is the caller's.
vtkSmartPointer<vtkActor> sphere_actor(vtkPoints* points, vtkFloatArray* radius, vtkUnsignedCharArray* colors,
                                       vtkCellArray* verts);
// A field as a number; UserError "PATH:LINE: 'FIELD' in column 'COLUMN' is not a number".
double csv_number(const std::string& path, int line, const std::string& field, const std::string& column);
// Margins of the slice around the box face, fractions of L (room for the title, scale bar, colour
// bar or legend); slice_rect frames them.
struct Margins {
    double left, right, bottom, top;
};
Margins slice_margins(const Frame& frame, const SliceOptions& o);
// Whether the slice draws a species legend (colour by species: every species present, one too).
bool slice_has_legend(const Frame& frame, const SliceOptions& o);
// Pixel size of the renderer's viewport (0, 0 when it has no window or the window no size).
std::pair<int, int> viewport_pixels(vtkRenderer* renderer);
// The overlay text's size in pixels for a view px_h pixels high (14 while it has no size).
inline int overlay_font_px(int px_h) {
    return px_h > 0 ? std::max(9, static_cast<int>(std::lround(0.032 * px_h))) : 14;
}
// Where the slice's side furniture sits right of the box face, in box edges L: laid out once for
// the PNG (slice_view.cpp, through VTK) and the vector figure (slice_figure.cpp).
struct SliceSide {
    static constexpr double color_bar_u = 1.05;      // the colour bar's left edge (its bottom: the face's)
    static constexpr double color_bar_box = 0.27;    // VTK's bar actor width, labels included
    static constexpr double color_bar_ratio = 0.25;  // the coloured bar's share of that width
    static constexpr double legend_marker_u = 1.08, legend_text_u = 1.13, legend_marker_r = 0.025;
    static constexpr double legend_top_gap = 0.04, legend_step = 0.08;  // first row below the top; rows apart
};

}  // namespace packlab::render::detail
