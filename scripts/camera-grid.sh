#!/bin/sh
# One speaker under four camera conditions (sim/webcam.hpp), for the README:
# docs/img/camera-conditions.png, a 2×2 grid of direct+mirror frames, each decoded from the
# recording (so the MJPEG blocking shows):
#   clean (the committed fixtures' camera) | webcam (the default for new scenes)
#   low light (15 % light, 33 ms, gain 2)  | motion blur (36 ms exposure, larger head motion)
#                                             + MJPEG q 50
#
#   scripts/camera-grid.sh                 # uses build/bin/mother
#   MOTHER=build-camera/bin/mother FRAME=40 scripts/camera-grid.sh
#
# Needs ffmpeg (frame extraction, labels, stacking). The scene is fixtures/scenes/apa-ipi-upu.yaml
# with its camera line replaced; the frame (default 25: the lips closing from [a] to [p] during
# a nod: ~10 px/frame at the lips) is rendered with the
# same seed in all four, so only the camera differs. Output ≤ ~300 KB: each cell is the frame's
# 640×300 band through both faces at full resolution (noise and blocking visible), the grid is
# palette-coded (256 colours, no dithering).
set -eu
cd "$(dirname "$0")/.."
MOTHER=${MOTHER:-build/bin/mother}
FRAME=${FRAME:-25}
OUT=${OUT:-/tmp/mother-camera-grid}
[ -x "$MOTHER" ] || { echo "camera-grid: $MOTHER not built (cmake --build build --target mother)" >&2; exit 2; }
command -v ffmpeg >/dev/null || { echo "camera-grid: ffmpeg not found" >&2; exit 2; }
mkdir -p "$OUT" docs/img
scene=fixtures/scenes/apa-ipi-upu.yaml
i=0
for cond in "clean|camera: {preset: clean}|clean" \
            "webcam|camera: {preset: webcam}|webcam (default)" \
            "low_light|camera: {preset: low_light}|low light" \
            "motion|camera: {preset: motion}|motion blur + MJPEG q50"; do
  name=${cond%%|*}; rest=${cond#*|}; block=${rest%%|*}; label=${rest#*|}
  y="$OUT/$name.yaml"
  sed "s/^camera: .*/$block/" "$scene" > "$y"
  # The motion condition moves the head more (scale 6): quick nods during speech.
  if [ "$name" = motion ]; then sed -i 's/^head_motion: .*/head_motion: {scale: 6.0}/' "$y"; fi
  "$MOTHER" simulate "$y" --frames $((FRAME + 1)) --quiet --out "$OUT/$name.mkv"
  ffmpeg -loglevel error -y -i "$OUT/$name.mkv" \
    -vf "select=eq(n\,$FRAME),crop=640:300:0:70,drawtext=text='$label':x=10:y=10:fontsize=22:fontcolor=white:box=1:boxcolor=black@0.55:boxborderw=5" \
    -frames:v 1 "$OUT/cell$i.png"
  i=$((i + 1))
done
ffmpeg -loglevel error -y -i "$OUT/cell0.png" -i "$OUT/cell1.png" -i "$OUT/cell2.png" \
  -i "$OUT/cell3.png" -filter_complex \
  "[0][1][2][3]xstack=inputs=4:layout=0_0|w0_0|0_h0|w0_h0,split[a][b];[a]palettegen=max_colors=256:stats_mode=full[p];[b][p]paletteuse=dither=none" \
  docs/img/camera-conditions.png
ls -l docs/img/camera-conditions.png
