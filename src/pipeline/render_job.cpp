#include "pipeline/render_job.h"

#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <random>
#include <system_error>
#include <thread>

#include "common/error.h"
#include "mux/mp4_writer.h"
#include "pipeline/image_io.h"
#include "pipeline/video_settings.h"
#include "render/contact_sheet.h"

namespace voiceface {
namespace fs = std::filesystem;

namespace {

// A directory of PNG frames is written as a hidden sibling and moved into place when
// complete, so an interrupted run leaves no directory that looks finished.
class PngDirectory {
public:
  PngDirectory(fs::path target, Overwrite overwrite) : target_(std::move(target)), overwrite_(overwrite) {
    std::error_code ec;
    if (fs::exists(target_, ec)) {
      if (!fs::is_directory(target_, ec)) throw OutputError(file_message(target_.string(), "exists and is not a directory"));
      if (!fs::is_empty(target_, ec) && overwrite_ == Overwrite::refuse)
        throw OutputError(file_message(target_.string(), "is not empty (pass --overwrite to replace its frames)"));
    }
    const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
    ensure_writable_directory(parent, false);
    // A name nobody uses: whatever is already beside the target, even a leftover of an
    // interrupted run, is not ours to delete. (Not mkdtemp: its 0700 would become the
    // finished directory's mode; mkdir applies the umask as any new directory gets.)
    std::random_device rd;
    for (int attempt = 0; temp_.empty(); ++attempt) {
      const fs::path candidate = parent / ("." + target_.filename().string() + ".part-" + std::to_string(rd() % 1000000u));
      if (fs::create_directory(candidate, ec)) temp_ = candidate;
      if (temp_.empty() && (ec || attempt == 100))
        throw OutputError(file_message(target_.string(), "cannot create its temporary directory beside it: " +
                                                             (ec ? ec.message() : std::string("every name is taken"))));
    }
  }
  ~PngDirectory() {
    if (!committed_) {
      std::error_code ec;
      fs::remove_all(temp_, ec);
    }
  }
  static std::string frame_name(std::int64_t n) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(n + 1));
    return name;
  }
  void write(std::int64_t n, const cv::Mat& frame) {
    try {
      write_image(frame, temp_ / frame_name(n), Overwrite::refuse);
    } catch (const OutputError&) {  // it names the hidden frame; the user knows the directory
      std::throw_with_nested(OutputError(file_message(target_.string(), "cannot write frame " + std::to_string(n + 1))));
    }
  }
  void commit() {
    std::error_code ec;
    if (fs::exists(target_, ec)) {
      // Existing directory (empty, or overwrite allowed): move the frames in one by one,
      // replacing same-named frames and leaving the user's other files alone.
      // Without --overwrite the directory was empty when the work started; a frame that
      // appeared in it since is not replaced.
      for (const auto& entry : fs::directory_iterator(temp_))
        move_into_place(entry.path(), target_ / entry.path().filename(), overwrite_);
      fs::remove(temp_, ec);
    } else {
      move_into_place(temp_, target_, Overwrite::refuse);
    }
    committed_ = true;
  }

private:
  fs::path target_, temp_;
  Overwrite overwrite_;
  bool committed_ = false;
};

// Frames drawn on a thread of their own, up to kDepth ahead of the caller, who encodes
// and writes them: drawing and encoding overlap instead of taking turns. Frames come out
// in order, each valid until release(). An exception from `draw` (or the frame check) is
// carried across and rethrown unchanged by next() for the frame it failed on, so its type
// still decides the exit code; when the caller stops early (an encoder failure, an
// interrupt at a progress event) the destructor stops the drawing thread and joins it.
class FramesAhead {
public:
  // Deep enough to ride out a slow frame on either side; each slot is one frame's pixels.
  static constexpr std::int64_t kDepth = 4;

  FramesAhead(const FrameFunction& draw, std::int64_t frames, int type, cv::Size size)
      : draw_(draw), frames_(frames), type_(type), size_(size), slots_(static_cast<std::size_t>(kDepth)) {
    for (cv::Mat& slot : slots_) slot.create(size, type);
    thread_ = std::thread([this] { draw_all(); });
  }
  ~FramesAhead() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  FramesAhead(const FramesAhead&) = delete;
  FramesAhead& operator=(const FramesAhead&) = delete;

  // Frame `n` (the one after the last released), waiting for it to be drawn.
  const cv::Mat& next(std::int64_t n) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return drawn_ > n || failure_; });
    if (drawn_ <= n) std::rethrow_exception(failure_);
    return slots_[slot_of(n)];
  }
  // The caller is done with frame `n`: its slot may take a new frame.
  void release(std::int64_t n) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      released_ = n + 1;
    }
    changed_.notify_all();
  }

private:
  static std::size_t slot_of(std::int64_t n) { return static_cast<std::size_t>(n % kDepth); }

  void draw_all() {
    try {
      for (std::int64_t n = 0; n < frames_; ++n) {
        {
          std::unique_lock<std::mutex> lock(mutex_);
          changed_.wait(lock, [&] { return stop_ || n - released_ < kDepth; });
          if (stop_) return;
        }
        // The slot is the drawing thread's alone until drawn_ passes n.
        const cv::Mat& frame = draw_(n);
        CV_Assert(frame.type() == type_ && frame.size() == size_);
        frame.copyTo(slots_[slot_of(n)]);
        {
          const std::lock_guard<std::mutex> lock(mutex_);
          drawn_ = n + 1;
        }
        changed_.notify_all();
      }
    } catch (...) {
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        failure_ = std::current_exception();
      }
      changed_.notify_all();
    }
  }

  const FrameFunction& draw_;
  const std::int64_t frames_;
  const int type_;
  const cv::Size size_;
  std::vector<cv::Mat> slots_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t drawn_ = 0;     // frames 0 .. drawn_ - 1 are in their slots
  std::int64_t released_ = 0;  // frames 0 .. released_ - 1 are done with
  bool stop_ = false;
  std::exception_ptr failure_;
  std::thread thread_;  // last: it starts once everything above exists
};

std::string format_time(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", seconds);
  return text;
}

}  // namespace

std::vector<PlannedOutput> planned_outputs(const OutputOptions& outputs) {
  std::vector<PlannedOutput> planned;
  if (outputs.video) planned.push_back({*outputs.video, false});
  if (outputs.png_dir) planned.push_back({*outputs.png_dir, true});
  if (outputs.contact_sheet) planned.push_back({*outputs.contact_sheet, false});
  return planned;
}

void check_outputs(const OutputOptions& outputs) { check_outputs(planned_outputs(outputs), outputs.overwrite); }

void write_outputs(const AudioSource& audio, FrameRate rate, std::int64_t frames, cv::Size size,
                   const FrameFunction& draw, const OutputOptions& outputs, ProgressSink& progress, bool alpha) {
  if (!outputs.has_any()) throw UsageError("nothing to write");
  if (frames <= 0) throw InputError(file_message(audio.info().source, "audio is too short for a single video frame"));

  std::optional<AtomicOutput> video_file;
  std::optional<mux::VideoWriter> video;
  // VideoWriter's messages name the hidden temporary file it writes; say which output it is.
  const auto writing_video = [&](const auto& action) {
    try {
      action();
    } catch (const OutputError&) {
      std::throw_with_nested(OutputError(file_message(outputs.video->string(), "cannot write the video")));
    }
  };
  if (outputs.video) {
    video_file.emplace(*outputs.video, outputs.overwrite);
    const mux::VideoSettings settings = video_settings_for(outputs, size, rate, alpha);
    writing_video([&] { video.emplace(video_file->temp_path(), settings, audio); });
  }
  std::optional<PngDirectory> png_dir;
  if (outputs.png_dir) png_dir.emplace(*outputs.png_dir, outputs.overwrite);

  // Contact sheet: evenly spaced frames, the first and the last included.
  std::vector<std::int64_t> sheet_frames;
  std::vector<cv::Mat> sheet_tiles;
  std::vector<std::string> sheet_captions;
  if (outputs.contact_sheet) {
    const int count = static_cast<int>(std::min<std::int64_t>(std::max(outputs.contact_sheet_frames, 1), frames));
    for (int i = 0; i < count; ++i)
      sheet_frames.push_back(count == 1 ? 0 : static_cast<std::int64_t>(i) * (frames - 1) / (count - 1));
  }

  progress.begin(video ? "render+encode" : "render", static_cast<long>(frames));
  std::size_t next_sheet = 0;
  FramesAhead drawn(draw, frames, alpha ? CV_8UC4 : CV_8UC3, size);
  for (std::int64_t n = 0; n < frames; ++n) {
    const cv::Mat& frame = drawn.next(n);
    if (video) writing_video([&] { video->write_frame(frame.data, frame.step); });
    if (png_dir) png_dir->write(n, frame);
    while (next_sheet < sheet_frames.size() && sheet_frames[next_sheet] == n) {
      // A transparent frame is shown over a checkerboard, as editors show transparency.
      sheet_tiles.push_back(alpha ? render::composite_over(frame, render::checkerboard(size)) : frame.clone());
      sheet_captions.push_back("frame " + std::to_string(n + 1) + "  " + format_time(rate.time_of(n)));
      ++next_sheet;
    }
    drawn.release(n);
    progress.advance(static_cast<long>(n + 1));
  }
  if (video) writing_video([&] { video->finish(); });
  progress.end();

  // Everything is complete: move the outputs into place.
  if (video) {
    video.reset();  // closes the file
    video_file->commit();
  }
  if (png_dir) png_dir->commit();
  if (outputs.contact_sheet) {
    const int columns = sheet_tiles.size() <= 4 ? static_cast<int>(sheet_tiles.size()) : 4;
    write_image(render::contact_sheet(sheet_tiles, sheet_captions, columns), *outputs.contact_sheet, outputs.overwrite);
  }
}

void render_face_video(const AudioSource& audio, const AuTrack& track, cv::Size size, const FaceLook& look,
                       const OutputOptions& outputs, ProgressSink& progress) {
  if (look.transparent) {
    render::TransparentFaceRenderer renderer(size, look.style, look.gains, look.blink_seed);
    write_outputs(audio, track.rate(), track.frames(), size,
                  [&](std::int64_t n) -> const cv::Mat& { return renderer.render(track, n); }, outputs, progress, true);
    return;
  }
  render::FaceRenderer renderer(size, look.style, look.gains, look.blink_seed,
                                look.background ? &*look.background : nullptr);
  write_outputs(audio, track.rate(), track.frames(), size,
                [&](std::int64_t n) -> const cv::Mat& { return renderer.render(track, n); }, outputs, progress);
}

void render_comparison_video(const AudioSource& audio, const std::vector<render::LabelledTrack>& tracks,
                             cv::Size size, const FaceLook& look, const OutputOptions& outputs,
                             ProgressSink& progress) {
  if (tracks.empty()) throw UsageError("nothing to compare");
  if (look.transparent)
    throw UsageError("compare draws its chart over the background: --background transparent is for render, make and batch");
  render::CompareRenderer renderer(size, tracks, look.style, look.gains, look.blink_seed,
                                   look.background ? &*look.background : nullptr);
  const AuTrack& first = tracks.front().track;
  write_outputs(audio, first.rate(), first.frames(), size,
                [&](std::int64_t n) -> const cv::Mat& { return renderer.render(n); }, outputs, progress);
}

}  // namespace voiceface
