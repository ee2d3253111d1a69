#include "pipeline/expression.h"

#include "common/error.h"
#include "render/rig.h"

namespace voiceface {

void Expression::check() const {
  shaping.check();
  if (!blink_rate) return;
  if (shaping.eyes_open) throw UsageError("--blink-rate and --no-blinks contradict each other: give one");
  if (shaping.mouth_only) throw UsageError("--mouth-only holds the eyes open: drop --blink-rate");
  render::BlinkSchedule(seed, *blink_rate);  // its range check
}

AuTrack apply_expression(const AuTrack& track, const Expression& expression) {
  expression.check();
  AuTrack shown = shape_track(track, expression.shaping);
  if (expression.blink_rate)
    shown = render::with_procedural_blinks(shown, render::BlinkSchedule(expression.seed, *expression.blink_rate));
  return shown;
}

AuTrack track_for_exports(const AuTrack& shown, const Expression& expression) {
  if (shown.has("AU45")) return shown;
  return render::with_procedural_blinks(shown, render::BlinkSchedule(expression.seed));
}

void write_exports(const AuTrack& shown, const Expression& expression,
                   const std::vector<exports::ExportRequest>& requests, const exports::ExportContext& context,
                   Overwrite overwrite) {
  if (requests.empty()) return;
  const AuTrack track = track_for_exports(shown, expression);
  for (const exports::ExportRequest& request : requests)
    exports::write_export(track, request.format, context, request.file, overwrite);
}

}  // namespace voiceface
