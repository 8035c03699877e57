#!/usr/bin/env bash
# make demo: the seed's relighting figures (§V) on the bundled attic, from the CLI.
# Captures the attic with POV-Ray (10x20 light directions, 512×256 equirect, with depth), encodes
# it to a .pif, and relights it under
#   Fig. 5  one white light, a blue and a yellow light (coloured directional lights);
#   Fig. 7  (a) a point light, (b) a directional light, (c) a spotlight, (d) a slide projector;
#           then an area light and an environment light (the seed suggests the first, PRT the
#           second);
#   Fig. 8  the panorama relit by several spotlights and a slide projector, and perspective
#           snapshots of it warped from the panorama (`plenillum view`) where the pillar and the
#           chair occlude the light;
# and renders POV-Ray's own image under each of these lights (same camera) to print PSNR. Every
# positional light sits in or above the open roof: the capture holds shadows for parallel light,
# so a light inside the room would be shadowed by walls behind it (docs/lights.md, "Shadows").
# Everything lands in out/demo/ (contact_sheet.png shows it all). Re-running resumes the capture.
# For a quick run: SIZE=128x64 (and GRID=6x12, LMAX=4) capture into out/demo-SIZE-GRID instead.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
PIL="$BUILD/bin/plenillum"
SIZE=${SIZE:-512x256}
GRID=${GRID:-10x20}
LMAX=${LMAX:-6}
if [[ $SIZE == 512x256 && $GRID == 10x20 ]]; then OUT=${OUT:-out/demo}; else
  OUT=${OUT:-out/demo-$SIZE-$GRID}; fi
SCENE=povray_templates/scenes/attic.pov
SLIDE=povray_templates/scenes/slide.png  # 96×64, made with oiiotool (docs/lights.md, "projector")
EYE=0,1.3,-1.5
VIEW=(--camera equirect --size "$SIZE" --eye "$EYE" --look-at 0,1.3,1)
mkdir -p "$OUT"
cp "$SLIDE" "$OUT/slide.png"  # the lights files name it relative to themselves
SUMMARY="$OUT/summary.txt"
: >"$SUMMARY"

echo "== capture: $SCENE, $GRID Gauss-Legendre light grid, $SIZE, depth pass"
"$PIL" capture povray "$SCENE" --grid "$GRID" "${VIEW[@]}" --probe --depth -o "$OUT/capture"

echo "== encode: l_max $LMAX, with the shadow layer (docs/shadows.md) and without (the seed's SH)"
"$PIL" encode "$OUT/capture" --lmax "$LMAX" -o "$OUT/attic.pif"
"$PIL" encode "$OUT/capture" --lmax "$LMAX" --no-shadows -o "$OUT/attic_plain.pif" >/dev/null
"$PIL" info "$OUT/attic.pif" | head -n 16

# --- the lights (POV-Ray coordinates; a direction points from the scene towards the light) ----
light() { cat >"$OUT/$1.json"; }
light single <<'JSON'
[{"type": "directional", "direction": [0.3, 0.8, -0.5], "color": [1, 1, 1], "intensity": 1}]
JSON
light blue_yellow <<'JSON'
[{"type": "directional", "direction": [-0.6, 0.7, -0.4], "color": [0.25, 0.4, 1.0], "intensity": 1},
 {"type": "directional", "direction": [0.7, 0.6, -0.3], "color": [1.0, 0.85, 0.2], "intensity": 1}]
JSON
light offgrid <<'JSON'
[{"type": "directional", "direction": [0.41, 0.83, -0.38], "color": [1, 1, 1], "intensity": 1}]
JSON
# Fig. 7(a): just above the skylight, between two rafters; inverse-square falloff.
light point <<'JSON'
[{"type": "point", "position": [1.2, 3.9, -1.6], "color": [1, 0.9, 0.75], "intensity": 8}]
JSON
# Fig. 7(c): above the roof, aimed at the chrome ball's corner of the floor.
light spot <<'JSON'
[{"type": "spot", "position": [0.6, 5.5, -2.8], "point_at": [0.3, 0, 1.4], "cone_angle": 22,
  "blend": 0.35, "color": [1, 0.95, 0.85], "intensity": 40}]
JSON
# Fig. 7(d): the bundled slide projected down onto the floor around the ball's stand.
light projector <<'JSON'
[{"type": "projector", "position": [1.2, 6.5, -3.0], "point_at": [0, 0, 1.5], "up": [0, 0, 1],
  "fov": 25, "image": "slide.png", "intensity": 150}]
JSON
# A 1.2 × 0.8 rectangle in the skylight: 36 stratified point lights, soft rafter shadows.
light area <<'JSON'
[{"type": "area", "position": [-1.2, 3.9, -1.6], "axis1": [1.2, 0, 0], "axis2": [0, 0, 0.8],
  "samples": 36, "color": [0.8, 0.9, 1], "intensity": 8}]
JSON
# Fig. 8(g): a warm spot on the chair, a cool one whose cone the pillar cuts, the slide.
light fig8 <<'JSON'
[{"type": "spot", "position": [-2.0, 5.5, -3.0], "point_at": [-2.8, 0.5, 1.6], "cone_angle": 20,
  "blend": 0.3, "color": [1, 0.75, 0.4], "intensity": 40},
 {"type": "spot", "position": [3.5, 5.5, -3.0], "point_at": [1.0, 0, 1.5], "cone_angle": 18,
  "blend": 0.3, "color": [0.45, 0.65, 1], "intensity": 45},
 {"type": "projector", "position": [1.2, 6.5, -3.0], "point_at": [0, 0, 1.5], "up": [0, 0, 1],
  "fov": 25, "image": "slide.png", "intensity": 150}]
JSON
# An environment: a 32×16 sky with a sun in the south-west, high enough to shine in through the
# open roof. 32×16 keeps POV-Ray's reference (one parallel light per pixel) quick.
if [[ ! -f "$OUT/sky.exr" ]]; then
  oiiotool --pattern fill:top=0.25,0.35,0.55:bottom=0.04,0.035,0.03 32x16 3 \
    --box:color=40,36,30:fill=1 28,3,28,3 -d float -o "$OUT/sky.exr"
fi
light environment <<'JSON'
[{"type": "environment", "image": "sky.exr", "intensity": 1}]
JSON

# relight NAME: the .pif under NAME.json to NAME.exr and NAME.png, and the plain-SH .pif to
# NAME_sh.exr/png; notes the relight time (with the shadow layer).
relight() {
  local line
  line=$("$PIL" relight "$OUT/attic.pif" --lights "$OUT/$1.json" -o "$OUT/$1.exr")
  echo "$line"
  oiiotool "$OUT/$1.exr" --colorconvert linear sRGB -o "$OUT/$1.png"
  RELIGHT_MS=$(sed -n 's/.* relit in \([0-9.]*\) ms.*/\1/p' <<<"$line")
  "$PIL" relight "$OUT/attic_plain.pif" --lights "$OUT/$1.json" -o "$OUT/$1_sh.exr" >/dev/null
  oiiotool "$OUT/$1_sh.exr" --colorconvert linear sRGB -o "$OUT/$1_sh.png"
}
# reference NAME [camera flags]: POV-Ray's own render under NAME.json, and the PSNR against it.
reference() {
  local name=$1 relit=${2:-$1}
  shift 2 || shift 1
  local camera=("${VIEW[@]}")
  [[ $# -gt 0 ]] && camera=("$@")
  "$PIL" capture povray "$SCENE" "${camera[@]}" --reference "$OUT/$name.json" \
    -o "$OUT/${relit}_povray.exr" >/dev/null
  oiiotool "$OUT/${relit}_povray.exr" --colorconvert linear sRGB -o "$OUT/${relit}_povray.png"
  COMPARE=$("$PIL" compare "$OUT/${relit}_povray.exr" "$OUT/$relit.exr")
  echo "   vs POV-Ray: $COMPARE"
  if [[ -f "$OUT/${relit}_sh.exr" ]]; then
    COMPARE_SH=$("$PIL" compare "$OUT/${relit}_povray.exr" "$OUT/${relit}_sh.exr")
    echo "   plain SH:   $COMPARE_SH"
  fi
}

for name in single blue_yellow; do
  echo "== relight: $name (Fig. 5)"
  relight "$name"
  printf "%-12s relit in %8s ms\n" "$name" "$RELIGHT_MS" >>"$SUMMARY"
done

echo "== relight: offgrid, a direction between the grid's, against POV-Ray"
relight offgrid
reference offgrid
printf "%-12s relit in %8s ms   %s\n" offgrid "$RELIGHT_MS" "$COMPARE" >>"$SUMMARY"
printf "%-12s plain SH          %s\n" offgrid "$COMPARE_SH" >>"$SUMMARY"
echo "   the raw samples, interpolated (the seed's Fig. 4):"
for interp in nearest bilinear bicubic; do
  "$PIL" relight "$OUT/capture" --interp "$interp" --lights "$OUT/offgrid.json" \
    -o "$OUT/offgrid_$interp.exr" >/dev/null
  printf "   raw %-9s " "$interp:"; "$PIL" compare "$OUT/offgrid_povray.exr" "$OUT/offgrid_$interp.exr"
done
oiiotool "$OUT/offgrid_bilinear.exr" --colorconvert linear sRGB -o "$OUT/offgrid_bilinear.png"
printf "%-12s raw bilinear      %s\n" offgrid \
  "$("$PIL" compare "$OUT/offgrid_povray.exr" "$OUT/offgrid_bilinear.exr")" >>"$SUMMARY"

for name in point spot projector area environment fig8; do
  echo "== relight: $name, against POV-Ray"
  relight "$name"
  reference "$name"
  printf "%-12s relit in %8s ms   %s\n" "$name" "$RELIGHT_MS" "$COMPARE" >>"$SUMMARY"
  printf "%-12s plain SH          %s\n" "$name" "$COMPARE_SH" >>"$SUMMARY"
done

# Fig. 8(h), (i): perspective snapshots warped from the relit panorama, and POV-Ray's
# perspective render from the same eye (look-at = eye + the yaw/pitch direction).
snapshot() {  # NAME YAW PITCH
  local name=$1 yaw=$2 pitch=$3 look
  look=$(awk -v e="$EYE" -v y="$yaw" -v p="$pitch" 'BEGIN {
    split(e, c, ","); r = atan2(0, -1) / 180;
    printf "%.6f,%.6f,%.6f", c[1] + cos(p*r)*sin(y*r), c[2] + sin(p*r), c[3] + cos(p*r)*cos(y*r) }')
  local line
  line=$("$PIL" view "$OUT/attic.pif" --lights "$OUT/fig8.json" --yaw "$yaw" --pitch "$pitch" \
    --fov 75 --size "$SIZE" -o "$OUT/$name.exr")
  echo "$line"
  oiiotool "$OUT/$name.exr" --colorconvert linear sRGB -o "$OUT/$name.png"
  reference fig8 "$name" --camera perspective --fov 75 --size "$SIZE" --eye "$EYE" --look-at "$look"
  printf "%-12s viewed in %8s ms   %s\n" "$name" \
    "$(sed -n 's/.* in \([0-9.]*\) ms;.*/\1/p' <<<"$line")" "$COMPARE" >>"$SUMMARY"
}
echo "== Fig. 8(h), (i): perspective snapshots of the fig8 panorama (plenillum view)"
snapshot fig8_pillar 50 -20
snapshot fig8_chair -45 -15

# The contact sheet: 4 columns of SIZE tiles, each labelled (when the font is there).
FONT=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
tile() {  # NAME LABEL
  if [[ -f $FONT ]]; then
    oiiotool "$OUT/$1.png" --text:x=6:y=16:size=13:color=1,1,0.6:font="$FONT" "$2" \
      -o "$OUT/tile_$1.png"
  else cp "$OUT/$1.png" "$OUT/tile_$1.png"; fi
  echo "$OUT/tile_$1.png"
}
echo "== contact sheet"
tiles=(
  "single:Fig 5/7b: one directional light" "blue_yellow:Fig 5b: blue + yellow lights"
  "offgrid_bilinear:off-grid, raw samples bilinear"
)
for t in "offgrid:off-grid directional" "point:Fig 7a: point light" "spot:Fig 7c: spotlight" \
         "projector:Fig 7d: slide projector" "area:area light (36 samples)" \
         "environment:environment light" "fig8:Fig 8g: spots + projector"; do
  tiles+=("${t%%:*}:${t#*:}, shadow layer" "${t%%:*}_povray:${t#*:}, POV-Ray"
          "${t%%:*}_sh:${t#*:}, plain SH")
done
tiles+=("fig8_pillar:Fig 8h: view of the pillar" "fig8_pillar_povray:pillar view, POV-Ray"
        "fig8_chair:Fig 8i: view of the chair" "fig8_chair_povray:chair view, POV-Ray")
files=()
for t in "${tiles[@]}"; do files+=("$(tile "${t%%:*}" "${t#*:}")"); done
oiiotool "${files[@]}" --mosaic:pad=4 3x10 -o "$OUT/contact_sheet.png"
rm -f "$OUT"/tile_*.png

ls -l "$OUT/attic.pif" | awk '{print "pif size: " $5 " bytes"}'
echo "== summary (relight time of the whole image; PSNR against POV-Ray's render)"
cat "$SUMMARY"
echo "results in $OUT/ (contact_sheet.png: each relit image next to POV-Ray's and plain SH's)"
