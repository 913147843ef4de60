// The OSMesa offscreen backend: a known scene renders to the right pixels, deterministically, with
// no X display, and absurd sizes are refused before any memory is taken.
#include <gtest/gtest.h>

#include <vtkActor.h>
#include <vtkPNGReader.h>
#include <vtkImageData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fake_display.hpp"
#include "offscreen.hpp"
#include "packlab/error.hpp"

namespace fs = std::filesystem;
using packlab::headless::OffscreenCanvas;

namespace {

// A red, unlit sphere filling the middle of a white 64x64 image.
void add_red_sphere(vtkRenderWindow* window) {
    auto sphere = vtkSmartPointer<vtkSphereSource>::New();
    sphere->SetRadius(1.0);
    sphere->SetThetaResolution(32);
    sphere->SetPhiResolution(32);
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputConnection(sphere->GetOutputPort());
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(1, 0, 0);
    actor->GetProperty()->LightingOff();  // flat colour: the centre pixel is exactly red
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    renderer->SetBackground(1, 1, 1);
    renderer->AddActor(actor);
    renderer->ResetCamera();
    window->AddRenderer(renderer);
}

std::array<int, 3> at(const std::vector<unsigned char>& rgb, int width, int x, int y) {
    const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

TEST(Offscreen, RendersWithADisplaySetAndNeverConnectsToIt) {
    // DISPLAY points at a socket that counts X clients and hangs up on them: an X render window
    // (what vtkRenderWindow::New() gives with Debian's VTK, RENDERING.md) would connect and abort.
    // The OSMesa canvas must draw the right pixels and never connect.
    packlab::testing::FakeDisplay x;
    ASSERT_EQ(::setenv("DISPLAY", x.display().c_str(), 1), 0);
    std::vector<unsigned char> rgb;
    {
        OffscreenCanvas canvas(64, 64);
        add_red_sphere(canvas.window());
        rgb = canvas.pixels();
    }
    ::unsetenv("DISPLAY");
    EXPECT_EQ(x.connections(), 0) << "the offscreen canvas connected to the X display " << x.display();
    ASSERT_EQ(rgb.size(), 64u * 64u * 3u);
    EXPECT_EQ(at(rgb, 64, 32, 32), (std::array<int, 3>{255, 0, 0}));
    EXPECT_EQ(at(rgb, 64, 0, 0), (std::array<int, 3>{255, 255, 255}));
}

TEST(Offscreen, RedSphereOnWhite) {
    OffscreenCanvas canvas(64, 64);
    add_red_sphere(canvas.window());
    const auto rgb = canvas.pixels();
    ASSERT_EQ(rgb.size(), 64u * 64u * 3u);
    EXPECT_EQ(at(rgb, 64, 32, 32), (std::array<int, 3>{255, 0, 0}));
    EXPECT_EQ(at(rgb, 64, 0, 0), (std::array<int, 3>{255, 255, 255}));
    EXPECT_EQ(at(rgb, 64, 63, 63), (std::array<int, 3>{255, 255, 255}));
    EXPECT_EQ(at(rgb, 64, 0, 63), (std::array<int, 3>{255, 255, 255}));
}

TEST(Offscreen, NonSquareSizeAndOrientation) {
    // 96 wide, 48 high: the read-back has that shape, and row 0 is the top.
    OffscreenCanvas canvas(96, 48);
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    renderer->SetBackground(0, 0, 1);
    renderer->SetViewport(0, 0.5, 1, 1);  // upper half blue
    auto lower = vtkSmartPointer<vtkRenderer>::New();
    lower->SetBackground(0, 1, 0);
    lower->SetViewport(0, 0, 1, 0.5);  // lower half green
    canvas.window()->AddRenderer(renderer);
    canvas.window()->AddRenderer(lower);
    const auto rgb = canvas.pixels();
    ASSERT_EQ(rgb.size(), 96u * 48u * 3u);
    EXPECT_EQ(at(rgb, 96, 10, 2), (std::array<int, 3>{0, 0, 255}));
    EXPECT_EQ(at(rgb, 96, 10, 45), (std::array<int, 3>{0, 255, 0}));
}

TEST(Offscreen, PngIsDeterministicAndReadable) {
    const fs::path dir = fs::temp_directory_path() / ("packlab_offscreen_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path a = dir / "a.png", b = dir / "b.png";
    {
        OffscreenCanvas canvas(64, 64);
        add_red_sphere(canvas.window());
        canvas.write_png(a.string());
    }
    {
        OffscreenCanvas canvas(64, 64);
        add_red_sphere(canvas.window());
        canvas.write_png(b.string());
    }
    ASSERT_TRUE(fs::exists(a));
    const std::string bytes_a = slurp(a), bytes_b = slurp(b);
    EXPECT_GT(bytes_a.size(), 8u);
    EXPECT_EQ(bytes_a.substr(1, 3), "PNG");
    EXPECT_EQ(bytes_a, bytes_b);
    // No temporary file is left beside the image.
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 2u);

    auto reader = vtkSmartPointer<vtkPNGReader>::New();
    reader->SetFileName(a.string().c_str());
    reader->Update();
    int dims[3];
    reader->GetOutput()->GetDimensions(dims);
    EXPECT_EQ(dims[0], 64);
    EXPECT_EQ(dims[1], 64);
    auto* centre = static_cast<unsigned char*>(reader->GetOutput()->GetScalarPointer(32, 32, 0));
    EXPECT_EQ(centre[0], 255);
    EXPECT_EQ(centre[1], 0);
    fs::remove_all(dir);
}

TEST(Offscreen, SeveralCanvasesInTurn) {
    for (int i = 0; i < 3; ++i) {
        OffscreenCanvas canvas(32 + 16 * i, 32);
        add_red_sphere(canvas.window());
        const auto rgb = canvas.pixels();
        EXPECT_EQ(at(rgb, 32 + 16 * i, (32 + 16 * i) / 2, 16), (std::array<int, 3>{255, 0, 0}));
    }
}

TEST(Offscreen, RefusesHugeAndEmptySizes) {
    EXPECT_THROW(OffscreenCanvas(100000, 100000), packlab::UserError);
    EXPECT_THROW(OffscreenCanvas(8193, 10), packlab::UserError);
    EXPECT_THROW(OffscreenCanvas(8192, 8192 + 1), packlab::UserError);
    EXPECT_THROW(OffscreenCanvas(0, 10), packlab::UserError);
    EXPECT_THROW(OffscreenCanvas(10, -5), packlab::UserError);
    try {
        OffscreenCanvas c(9000, 9000);
        FAIL();
    } catch (const packlab::UserError& e) {
        EXPECT_NE(std::string(e.what()).find("image size 9000x9000 is too large"), std::string::npos) << e.what();
    }
}
