// pif_write_options, capture_peak (see write_options.h).
#include "encode/write_options.h"

#include <algorithm>

#include "encode/sample_peak.h"
#include "util/error.h"

namespace plenillum {

PifWriteOptions pif_write_options(const CodecChoice& a, int count, double peak) {
  PifWriteOptions o;
  o.tile_size = a.tile_size;
  o.order_energy_fraction = a.adaptive_order;
  o.constant_fraction = a.constant_fraction;
  o.codec.kind = parse_codec_kind(a.codec, "codec");
  std::string color =
      a.color == "auto" ? (o.codec.kind == CodecKind::raw ? "rgb" : "ycocg") : a.color;
  o.codec.color = parse_color_space(color, "color");
  if (a.matrix != "flat" && a.matrix != "jpeg")
    throw Error("matrix: expected flat or jpeg, got '" + a.matrix + "'");
  o.codec.matrix = a.matrix == "jpeg" ? QuantMatrix::jpeg : QuantMatrix::flat;
  if (o.codec.kind == CodecKind::dct)
    o.codec.plane_steps =
        steps_for_target_psnr(peak > 0 ? peak : 1.0, a.quality_db, 3, count, o.codec.color);
  return o;
}

void add_shadow_layer(PifWriteOptions& options, const ShadowLayer& layer) {
  if (layer.empty()) return;
  options.visibility_hull = encode_hull(layer.hull);
  options.shadow_selector = encode_selector(layer.traced);
  if (layer.has_ambient()) options.ambient_visibility = encode_ambient(layer.ambient);
}

float capture_peak(const CaptureStack& capture) {
  SamplePeak peak;
  peak.add(capture.samples.data(), capture.samples.size());
  return peak.peak();
}

}  // namespace plenillum
