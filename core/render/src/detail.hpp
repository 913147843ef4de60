// Helpers shared by the render pipelines (not installed).
#pragma once
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "packlab/metric.hpp"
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
// continuous map with 5 labels.
void set_color_bar_scale(vtkScalarBarActor* bar, const std::string& colormap, const std::vector<double>& values,
                         double lo, double hi);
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
// Pixel size of the renderer's viewport (0, 0 when it has no window or the window no size).
std::pair<int, int> viewport_pixels(vtkRenderer* renderer);

}  // namespace packlab::render::detail
