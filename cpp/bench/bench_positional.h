// Positional lights in the bench: the synthetic room the timing rows relight, the bench's point,
// spot and area lights (also rendered by POV-Ray for the attic's PSNR rows), and the timing rows.
#pragma once

#include <string>
#include <vector>

#include "bench/bench.h"
#include "codec/coefficient_maps.h"
#include "light/lights.h"
#include "relight/positional.h"

namespace plenillum {

struct PositionalScene {
  CoefficientMaps maps;
  SurfacePoints points;
};

// Random maps and the depth of an equirect eye inside a 10×4×10 box (every pixel a surface).
PositionalScene synthetic_room(int width, int height, int lmax);

// Point light i of n (core frame), a spot, and a rectangular area light with `samples` samples,
// all inside the attic (and the synthetic room), under its roof.
Light bench_point_light(int i, int n);
Light bench_spot_light();
Light bench_area_light(int samples);

// Bytes a positional relight must read: the maps, the surface points, the output.
double positional_bytes(const CoefficientMaps& maps, const SurfacePoints& points);

// Rows (group "positional"), l_max 4 (point also 6): at 1024×256 point, spot, area 16 and 64
// samples, 1/2/4/8 point lights of one colour and 4 of different colours, and the previous
// per-pixel path; at 1024×512 point, spot, area 16 samples and 8 point lights.
void bench_positional(const Bandwidth& bw, BenchReport& report);

// Rows (group "positional"): the bench scene's capture (with depth) relit by `maps` under the
// point, spot and area light, each against POV-Ray's render of the same light.
struct BenchOptions;
struct CaptureStack;
void bench_positional_scene(const BenchOptions& options, const Bandwidth& bw,
                            const CaptureStack& capture, const CoefficientMaps& maps,
                            const std::string& maps_name, BenchReport& report);

}  // namespace plenillum
