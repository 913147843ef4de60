// The slice view exported at a chosen size: drawn again offscreen at that many pixels (not a
// grab of the widget), with the view's pan and zoom and its overlay scaled with the image, and
// written as PNG with the print resolution recorded (render/image_file.hpp).
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/render/slice_view.hpp"

class vtkCamera;

namespace packlab::gui {

struct SliceExportSize {
    int width = 0, height = 0;  // pixels
    double dpi = 0.0;           // recorded in the file when > 0
};

// The pixels for an image `width` wide in `unit` (px, mm, in) at `dpi`, its height following a
// view of view_width x view_height pixels (what is exported is what the view shows). UserError
// naming the value for a bad width, unit or dpi, or a size beyond render::check_image_size.
SliceExportSize slice_export_size(double width, const std::string& unit, double dpi, int view_width, int view_height);

// Draws the slab of `frame` with `options` (as the view draws it: no box scale bar) through the
// view's `camera` at `size` offscreen, with the view's overlay scaled by size.width / view_width,
// and writes `png_path` atomically (a failed write leaves an existing file as it was). Returns the
// number of particles drawn; UserError when the slab is empty or the file cannot be written.
std::size_t export_slice_png(const Frame& frame, const render::SliceOptions& options, vtkCamera* camera,
                             int view_width, const SliceExportSize& size, const std::string& png_path);

// The same export as SVG or PDF (`path`'s extension; render/slice_figure.hpp): the slab through
// the view's camera as vector circles, with the view's overlay (scale bar, axes) as vector shapes,
// the page size.width / size.dpi inches wide. What the vector file shows differently from the PNG
// goes to `warnings`. Returns the number of particles drawn; UserError as export_slice_png, or for
// a file that is not *.svg or *.pdf.
std::size_t export_slice_vector(const Frame& frame, const render::SliceOptions& options, vtkCamera* camera,
                                int view_width, const SliceExportSize& size, const std::string& path,
                                std::vector<std::string>& warnings);

}  // namespace packlab::gui
