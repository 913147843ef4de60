// Raster image files of the views: the size limits both front ends accept, PNG encoding with the
// print resolution recorded (pHYs), and an edge given in mm or inches at a dpi turned into pixels.
// The headless `packlab render` and the GUI's export both write through here.
#pragma once
#include <string>

class vtkImageData;

namespace packlab::render {

// Largest accepted image: each edge 1..max_image_edge pixels, at most max_image_pixels in all
// (an offscreen buffer is width*height*4 bytes plus VTK's own framebuffers).
constexpr int max_image_edge = 8192;
constexpr long long max_image_pixels = 64LL * 1024 * 1024;

// Throws UserError("image size WxH is too large: ...") or ("... must be at least 1") unless the
// size is accepted.
void check_image_size(int width, int height);

// Accepted print resolutions, dots per inch.
constexpr double min_dpi = 10.0, max_dpi = 10000.0;
// UserError("WHAT N: ...") unless min_dpi <= dpi <= max_dpi.
void check_dpi(double dpi, const std::string& what = "dpi");

// The pixels of an image edge `length` long in `unit` ("px", "mm" or "in") at `dpi`: px as given,
// otherwise length / 25.4 mm x dpi, rounded. UserError for an unknown unit, a length that is not
// positive, or a bad dpi (not checked against the size limits: check_image_size does that).
int pixels_for_length(double length, const std::string& unit, double dpi);

// `image` (unsigned char RGB or RGBA, VTK's bottom-up rows) as PNG bytes; with dpi > 0 the file
// says so in a pHYs chunk (pixels per metre, as print and layout programs read it).
std::string png_bytes(vtkImageData* image, double dpi = 0.0);

// The dpi recorded in PNG bytes (0 when there is no pHYs chunk or it is not in metres).
double png_dpi(const std::string& png);

}  // namespace packlab::render
