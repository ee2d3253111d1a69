#pragma once
// Image files through OpenImageIO: background images in, PNG frames and contact sheets
// out. The renderer works on cv::Mat (8-bit BGR); this is the only place that touches
// image file formats.
#include <filesystem>

#include <opencv2/core.hpp>

#include "common/atomic_output.h"

namespace voiceface {

// Any format OpenImageIO reads (PNG, JPEG, TIFF, EXR, ...), as 8-bit BGR. Grey images are
// expanded, alpha is composited over black. Throws InputError naming the file.
cv::Mat read_image_bgr(const std::filesystem::path& path);

// Writes an 8-bit BGR image, or BGRA with straight alpha (an RGBA PNG, written as is:
// PNG's alpha is straight too); the format follows the extension (.png, .jpg, .tif, ...).
// Encoded in memory, then written to a temporary file with every write checked and
// renamed, so a failed write (a full disk) is an OutputError and leaves nothing behind.
void write_image(const cv::Mat& image, const std::filesystem::path& path, Overwrite overwrite);

}  // namespace voiceface
