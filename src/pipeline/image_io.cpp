#include "pipeline/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <vector>

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace voiceface {
namespace fs = std::filesystem;

cv::Mat read_image_bgr(const fs::path& path) {
  if (!fs::exists(path)) throw InputError(file_message(path.string(), "image file does not exist"));
  auto input = OIIO::ImageInput::open(path.string());
  if (!input) throw InputError(file_message(path.string(), "cannot read image: " + OIIO::geterror()));
  const OIIO::ImageSpec& spec = input->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    throw InputError(file_message(path.string(), "image has no pixels"));
  const int channels = std::min(spec.nchannels, 4);
  cv::Mat pixels(spec.height, spec.width, CV_8UC(channels));
  if (!input->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, pixels.data))
    throw InputError(file_message(path.string(), "cannot decode image: " + input->geterror()));
  input->close();

  // Alpha is composited over black so transparent areas read as the dark edge. OpenImageIO
  // hands out associated (premultiplied) alpha whatever the file stores, so its colour
  // channels already are the image over black: the alpha channel is simply dropped.
  cv::Mat bgr;
  switch (channels) {
    case 1: cv::cvtColor(pixels, bgr, cv::COLOR_GRAY2BGR); break;
    case 2: {  // grey + alpha
      cv::Mat grey;
      cv::extractChannel(pixels, grey, 0);
      cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
      break;
    }
    case 3: cv::cvtColor(pixels, bgr, cv::COLOR_RGB2BGR); break;
    default: cv::cvtColor(pixels, bgr, cv::COLOR_RGBA2BGR); break;
  }
  return bgr;
}

void write_image(const cv::Mat& image, const fs::path& path, Overwrite overwrite) {
  CV_Assert(image.type() == CV_8UC3 || image.type() == CV_8UC4);
  const int channels = image.channels();
  AtomicOutput output(path, overwrite);
  // The image is encoded into memory and written by AtomicOutput, which checks every
  // write: OpenImageIO's PNG writer ignores write errors, and on a full disk it left
  // empty frames behind and reported success.
  std::vector<unsigned char> encoded;
  OIIO::Filesystem::IOVecOutput memory(encoded);
  auto out = OIIO::ImageOutput::create(output.temp_path().string(), &memory);
  if (!out) throw OutputError(file_message(path.string(), "no image writer for this extension: " + OIIO::geterror()));
  if (!out->supports("ioproxy"))
    throw OutputError(file_message(path.string(), std::string("the ") + out->format_name() +
                                                      " writer cannot encode into memory; write PNG instead"));
  cv::Mat rgb;
  cv::cvtColor(image, rgb, channels == 4 ? cv::COLOR_BGRA2RGBA : cv::COLOR_BGR2RGB);
  OIIO::ImageSpec spec(rgb.cols, rgb.rows, channels, OIIO::TypeDesc::UINT8);
  // OpenImageIO takes alpha in memory to be associated (premultiplied) and divides it out
  // when a format stores it straight; ours is straight already.
  if (channels == 4) spec.attribute("oiio:UnassociatedAlpha", 1);
  if (!out->open(output.temp_path().string(), spec) ||
      !out->write_image(OIIO::TypeDesc::UINT8, rgb.data, channels, static_cast<OIIO::stride_t>(rgb.step)) ||
      !out->close())
    throw OutputError(file_message(path.string(), "cannot write image: " + out->geterror()));
  output.write_temp(encoded.data(), encoded.size());
  output.commit();
}

}  // namespace voiceface
