// The headless rendering backend: an OSMesa (CPU) GL context wrapped by a VTK generic render window,
// read back to pixels or a PNG. No X display is ever opened (see docs RENDERING.md).
#pragma once
#include <string>
#include <vector>

#include <GL/osmesa.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkSmartPointer.h>

#include "packlab/render/image_file.hpp"

class vtkRenderWindow;

namespace packlab::headless {

// The size limits are the GUI's export's too (render/image_file.hpp).
using render::check_image_size;
using render::max_image_edge;
using render::max_image_pixels;

// One offscreen image: an OSMesa core-profile context (RGBA, depth 24, stencil 8, GL >= 3.2) current
// on its own buffer, and a vtkGenericOpenGLRenderWindow drawing into it. Add renderers (or give the
// window to a vtkContextView), then write_png() or pixels(). A canvas makes its context current when
// constructed; use one canvas at a time (construct, render, destroy) per thread.
class OffscreenCanvas {
public:
    OffscreenCanvas(int width, int height);
    ~OffscreenCanvas();
    OffscreenCanvas(const OffscreenCanvas&) = delete;
    OffscreenCanvas& operator=(const OffscreenCanvas&) = delete;

    vtkRenderWindow* window();
    int width() const { return m_width; }
    int height() const { return m_height; }

    // Renders the window and returns its RGB pixels, width*height*3 bytes, row 0 at the TOP (as in
    // the PNG file).
    std::vector<unsigned char> pixels();

    // Renders the window and writes it as an RGB PNG, to a temporary name then renamed into place
    // (UserError if the file cannot be written; nothing is left behind). dpi > 0 is recorded in
    // the file (pHYs).
    void write_png(const std::string& path, double dpi = 0.0);

    // The PNG bytes write_png would write.
    std::string png_bytes(double dpi = 0.0);

private:
    int m_width = 0, m_height = 0;
    std::vector<unsigned char> m_buffer;  // OSMesa's colour buffer, width*height*4
    OSMesaContext m_context = nullptr;
    vtkSmartPointer<vtkGenericOpenGLRenderWindow> m_window;
};

}  // namespace packlab::headless
