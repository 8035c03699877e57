// The projection's arithmetic, made independent of how the pixels are cut up: every output value
// Y[k][j] = Σ_n P[k][n]·S[n][j] is summed in the order n = 0, 1, … with one float multiply and
// one add per term, by the same vector code for every column (a short last panel is padded), so
// a pixel's coefficients are bit-identical whether it is projected in a strip of 16 rows, in the
// whole image, by one thread or by two. The streamed encoder relies on it (byte-identical .pif
// whatever the memory budget).
#pragma once

#include <cstddef>
#include <vector>

#include "sh/projection.h"

namespace plenillum {

// The projector in float, with the columns of skipped directions dropped (their samples are
// exactly zero, and adding P·0 never changes a float sum).
struct FloatProjector {
  int rows = 0, cols = 0;
  std::vector<float> by_column;  // [n][k]: column n's K values together (what the kernel reads)
  std::vector<int> directions;   // grid direction of each kept column
};

// `keep[n]` says whether direction n is kept (not skipped).
FloatProjector float_projector(const Projector& projector, const std::vector<bool>& keep);

// out[k][j] = Σ_n P[k][n]·rows[n][j] for j in [0, m): rows[n] points at m floats of direction
// `directions[n]`, out[k] at m floats. Parallel (OpenMP) over column panels.
void apply_projector(const FloatProjector& p, const float* const* rows, size_t m,
                     float* const* out);

}  // namespace plenillum
