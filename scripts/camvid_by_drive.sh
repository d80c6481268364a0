#!/usr/bin/env bash
# CamVid labelling scored the honest way (docs/results.md, "CamVid by drive"): leave one drive
# out over train + val (0001TP, 0006R0, 0016E5), then the classic train -> val split.
#
#   scripts/camvid_by_drive.sh [--out DIR] [--crf-every N] [--skip-val] [-- TRAIN_ARGS...]
#
# For each drive: `semap train` on the other two drives' images, `semap label` on the drive's.
# The three folds' predictions are pooled and scored by `semap eval-labels --by-drive`, one line
# per held-out drive. The CRF (Potts, then Potts + P^N) runs on every N-th image of each drive
# (default 4), beside the unary scored on the same images. TRAIN_ARGS go to every `semap train`
# (docs/results.md used `-- --normalise`).
# Needs ../shared/data/camvid and a built semap (build/release/app/semap, or $SEMAP).
set -euo pipefail
shopt -s nullglob
cd "$(dirname "$0")/.."

out=out/camvid_by_drive
crf_every=4
val=1
train_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --crf-every) crf_every="$2"; shift 2 ;;
    --skip-val) val=0; shift ;;
    --) shift; train_args=("$@"); break ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "camvid_by_drive.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
semap=${SEMAP:-build/release/app/semap}
camvid=../shared/data/camvid
[ -d "$camvid/train" ] || { echo "camvid_by_drive.sh: $camvid not found" >&2; exit 1; }
[ -x "$semap" ] || { echo "camvid_by_drive.sh: $semap not built" >&2; exit 1; }

# Links the images and labels of `drives` (of split train and val) into $1/images, $1/labels.
link_drives() {
  local dir=$1 every=$2; shift 2
  mkdir -p "$dir/images" "$dir/labels"
  local n=0
  for drive in "$@"; do
    for split in train val; do
      for image in "$camvid/$split/${drive}_"*.png; do
        if [ $((n++ % every)) -eq 0 ]; then
          ln -sf "$(realpath "$image")" "$dir/images/"
          ln -sf "$(realpath "$camvid/${split}annot/$(basename "$image")")" "$dir/labels/"
        fi
      done
    done
  done
}

# fold NAME TEST_DIR TRAIN_DRIVES...: train, label every test image, CRF on every crf_every-th.
fold() {
  local name=$1 test=$2; shift 2
  local f=$out/$name
  "$semap" train --images "$f/train/images" --labels "$f/train/labels" --labelset camvid11 \
    --out "$f/model.semapseg" "${train_args[@]}" > "$f/train.log" 2>&1
  "$semap" label "$test/images" --model "$f/model.semapseg" --out "$f/unary" > "$f/label.log" 2>&1
  for crf in potts pn; do
    mkdir -p "$f/crf_images"
    for image in "$test/crf_images"/*.png; do ln -sf "$(realpath "$image")" "$f/crf_images/"; done
    "$semap" crf "$f/crf_images" --scores "$f/unary/scores" --labelset camvid11 --crf "$crf" \
      --model "$f/model.semapseg" --out "$f/$crf" > "$f/$crf.log" 2>&1
  done
}

rm -rf "$out"
drives=(0001TP 0006R0 0016E5)
for held in "${drives[@]}"; do
  others=()
  for d in "${drives[@]}"; do [ "$d" != "$held" ] && others+=("$d"); done
  link_drives "$out/$held/train" 1 "${others[@]}"
  link_drives "$out/$held/test" 1 "$held"
  mkdir -p "$out/$held/test/crf_images"
  n=0
  for image in "$out/$held/test/images"/*.png; do
    [ $((n++ % crf_every)) -eq 0 ] && ln -sf "$(realpath "$image")" "$out/$held/test/crf_images/"
  done
  echo "camvid_by_drive.sh: holding out $held ($(ls "$out/$held/test/images" | wc -l) images)"
  fold "$held" "$out/$held/test" "${others[@]}"
done

# Pool the folds: every image was predicted once, by the fold that did not train on it.
# score NAME PRED GT: the pooled PRED/index of every fold against ground truth GT (all | crf).
score() {
  local name=$1 pred=$2 gt=$3
  mkdir -p "$out/pooled/$name" "$out/pooled/gt_$gt"
  for held in "${drives[@]}"; do
    for p in "$out/$held/$pred/index"/*.png; do ln -sf "$(realpath "$p")" "$out/pooled/$name/"; done
    local images=images
    [ "$gt" = crf ] && images=crf_images
    for image in "$out/$held/test/$images"/*.png; do
      ln -sf "$(realpath "$out/$held/test/labels/$(basename "$image")")" "$out/pooled/gt_$gt/"
    done
  done
  echo "== leave one drive out: $name"
  "$semap" eval-labels --labelset camvid11 --gt "$out/pooled/gt_$gt" --pred "$out/pooled/$name" \
    --by-drive --out "$out/$name.json" | sed -n '/^ *frames/,$p'
}
score unary unary all
score unary_crf_images unary crf
for crf in potts pn; do score "$crf" "$crf" crf; done

if [ "$val" = 1 ]; then
  mkdir -p "$out/val"
  "$semap" train --images "$camvid/train" --labels "$camvid/trainannot" --labelset camvid11 \
    --out "$out/val/model.semapseg" "${train_args[@]}" > "$out/val/train.log" 2>&1
  "$semap" label "$camvid/val" --model "$out/val/model.semapseg" --out "$out/val/unary" \
    > "$out/val/label.log" 2>&1
  "$semap" crf "$camvid/val" --scores "$out/val/unary/scores" --labelset camvid11 --crf pn \
    --model "$out/val/model.semapseg" --out "$out/val/pn" > "$out/val/pn.log" 2>&1
  echo "== train -> val (val shares its drive with train): unary, then Potts + P^N"
  for pred in unary pn; do
    "$semap" eval-labels --labelset camvid11 --gt "$camvid/valannot" --pred "$out/val/$pred/index" \
      --out "$out/val/$pred.json" | grep "global accuracy"
  done
fi
