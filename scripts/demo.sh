#!/usr/bin/env bash
# make demo: capture the bundled attic with POV-Ray (200 light directions, 512×256 equirect),
# encode it to a .pif, relight it under one light, a blue and a yellow light (the seed's
# Fig. 5) and a direction off the grid, and measure that last one against POV-Ray's own render.
# Everything lands in out/demo/. Re-running resumes the capture instead of rendering it again.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
PIL="$BUILD/bin/plenillum"
OUT=out/demo
SCENE=povray_templates/scenes/attic.pov
VIEW=(--camera equirect --size 512x256 --eye 0,1.3,-1.5 --look-at 0,1.3,1)
LMAX=${LMAX:-6}
mkdir -p "$OUT"

echo "== capture: $SCENE, 10x20 Gauss-Legendre light grid"
"$PIL" capture povray "$SCENE" --grid 10x20 "${VIEW[@]}" --probe -o "$OUT/capture"

echo "== encode: l_max $LMAX"
"$PIL" encode "$OUT/capture" --lmax "$LMAX" -o "$OUT/attic.pif"
"$PIL" info "$OUT/attic.pif" | head -n 12

# Light directions are POV-Ray coordinates, pointing from the scene towards the light.
cat > "$OUT/single.json" <<'JSON'
[{"type": "directional", "direction": [0.3, 0.8, -0.5], "color": [1, 1, 1], "intensity": 1}]
JSON
cat > "$OUT/blue_yellow.json" <<'JSON'
[{"type": "directional", "direction": [-0.6, 0.7, -0.4], "color": [0.25, 0.4, 1.0], "intensity": 1},
 {"type": "directional", "direction": [0.7, 0.6, -0.3], "color": [1.0, 0.85, 0.2], "intensity": 1}]
JSON
cat > "$OUT/offgrid.json" <<'JSON'
[{"type": "directional", "direction": [0.41, 0.83, -0.38], "color": [1, 1, 1], "intensity": 1}]
JSON

for name in single blue_yellow offgrid; do
  echo "== relight: $name"
  "$PIL" relight "$OUT/attic.pif" --lights "$OUT/$name.json" -o "$OUT/$name.exr"
  "$PIL" relight "$OUT/attic.pif" --lights "$OUT/$name.json" -o "$OUT/$name.png" >/dev/null
done

echo "== POV-Ray's own render of the off-grid light"
"$PIL" capture povray "$SCENE" "${VIEW[@]}" --reference "$OUT/offgrid.json" -o "$OUT/offgrid_povray.exr"
oiiotool "$OUT/offgrid_povray.exr" --colorconvert linear sRGB -o "$OUT/offgrid_povray.png"

echo "== accuracy at the off-grid direction (linear radiance)"
printf "SH l_max %s:      " "$LMAX"; "$PIL" compare "$OUT/offgrid_povray.exr" "$OUT/offgrid.exr"
for interp in nearest bilinear bicubic; do
  "$PIL" relight "$OUT/capture" --interp "$interp" --lights "$OUT/offgrid.json" \
    -o "$OUT/offgrid_$interp.exr" >/dev/null
  printf "raw %-9s    " "$interp:"; "$PIL" compare "$OUT/offgrid_povray.exr" "$OUT/offgrid_$interp.exr"
done

oiiotool "$OUT/single.png" "$OUT/blue_yellow.png" "$OUT/offgrid.png" "$OUT/offgrid_povray.png" \
  --mosaic:pad=4 2x2 -o "$OUT/contact_sheet.png"
ls -l "$OUT/attic.pif" | awk '{print "pif size: " $5 " bytes"}'
echo "results in $OUT/ (contact_sheet.png: single, blue+yellow, off-grid relit, off-grid POV-Ray)"
