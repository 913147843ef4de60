// Raster image files: size limits, PNG with a pHYs chunk, edges in print units.
#include "packlab/render/image_file.hpp"

#include <fmt/format.h>
#include <vtkImageData.h>
#include <vtkPNGWriter.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "packlab/error.hpp"

namespace packlab::render {

namespace {
constexpr double mm_per_inch = 25.4;
constexpr std::size_t signature_bytes = 8, ihdr_bytes = 4 + 4 + 13 + 4;  // length, type, data, CRC

void put_u32(std::string& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((v >> shift) & 0xff));
}

std::uint32_t get_u32(const std::string& s, std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 4; ++k) v = v << 8 | static_cast<unsigned char>(s[at + k]);
    return v;
}
}  // namespace

void check_image_size(int width, int height) {
    if (width < 1 || height < 1)
        throw UserError(fmt::format("image size {}x{} is too small: width and height must be at least 1", width,
                                    height));
    const long long pixels = static_cast<long long>(width) * height;
    if (width > max_image_edge || height > max_image_edge || pixels > max_image_pixels)
        throw UserError(fmt::format("image size {}x{} is too large: at most {} pixels a side and {} megapixels in all",
                                    width, height, max_image_edge, max_image_pixels / (1024 * 1024)));
}

void check_dpi(double dpi, const std::string& what) {
    if (!(dpi >= min_dpi && dpi <= max_dpi))
        throw UserError(fmt::format("{} {}: the print resolution must be {} to {} dots per inch", what, dpi, min_dpi,
                                    max_dpi));
}

int pixels_for_length(double length, const std::string& unit, double dpi) {
    if (!(length > 0.0) || !std::isfinite(length))
        throw UserError(fmt::format("image width {} {}: must be a positive number", length, unit));
    double px = 0.0;
    if (unit == "px") px = length;
    else {
        check_dpi(dpi);
        if (unit == "mm") px = length / mm_per_inch * dpi;
        else if (unit == "in") px = length * dpi;
        else throw UserError(fmt::format("image width unit '{}': allowed px, mm, in", unit));
    }
    // Above any accepted edge: let check_image_size say so with the number, without overflow.
    return px >= 1e9 ? 1000000000 : static_cast<int>(std::lround(px));
}

std::string png_bytes(vtkImageData* image, double dpi) {
    auto writer = vtkSmartPointer<vtkPNGWriter>::New();
    writer->SetInputData(image);
    writer->WriteToMemoryOn();
    writer->Write();
    vtkUnsignedCharArray* bytes = writer->GetResult();
    if (bytes == nullptr || bytes->GetNumberOfValues() == 0) throw std::runtime_error("PNG encoding failed");
    std::string png(reinterpret_cast<const char*>(bytes->GetPointer(0)), static_cast<std::size_t>(bytes->GetNumberOfValues()));
    if (!(dpi > 0.0)) return png;
    // vtkPNGWriter has no resolution setting: a pHYs chunk goes right after IHDR (PNG 1.2, 4.2.4.2:
    // before the image data), with its CRC over the type and the data.
    if (png.size() < signature_bytes + ihdr_bytes || png.compare(signature_bytes + 4, 4, "IHDR") != 0)
        throw std::runtime_error("PNG encoding gave no IHDR chunk");
    const auto per_metre = static_cast<std::uint32_t>(std::lround(dpi / (mm_per_inch * 1e-3)));
    std::string chunk;
    put_u32(chunk, 9);
    chunk += "pHYs";
    put_u32(chunk, per_metre);
    put_u32(chunk, per_metre);
    chunk.push_back(1);  // unit: the metre
    const auto crc = crc32(0L, reinterpret_cast<const Bytef*>(chunk.data() + 4), static_cast<uInt>(chunk.size() - 4));
    put_u32(chunk, static_cast<std::uint32_t>(crc));
    png.insert(signature_bytes + ihdr_bytes, chunk);
    return png;
}

double png_dpi(const std::string& png) {
    std::size_t at = signature_bytes;
    while (at + 12 <= png.size()) {
        const std::uint32_t length = get_u32(png, at);
        if (png.compare(at + 4, 4, "pHYs") == 0 && length == 9 && at + 8 + 9 <= png.size())
            return png[at + 16] == 1 ? get_u32(png, at + 8) * (mm_per_inch * 1e-3) : 0.0;
        if (png.compare(at + 4, 4, "IDAT") == 0) break;
        at += 12 + static_cast<std::size_t>(length);
    }
    return 0.0;
}

}  // namespace packlab::render
