#!/usr/bin/env bash
# CamVid labelling scored the honest way (docs/results.md, "CamVid by drive"): leave one drive
# out over train + val (0001TP, 0006R0, 0016E5), then the classic train -> val split, then the
# model to label new drives with, trained on all three.
#
#   scripts/camvid_by_drive.sh [--out DIR] [--crf-every N] [--steps folds,val,all,inner]
#                              [--folds DRIVES] [--fold-args DRIVE ARGS]... [-- TRAIN_ARGS...]
#
# folds: for each drive, `semap train` on the other two drives' images, `semap label` on the
# drive's. The three folds' predictions are pooled and scored by `semap eval-labels --by-drive`,
# one line per held-out drive. The CRF (Potts, then Potts + P^N) runs on every N-th image of
# each drive (default 4), beside the unary scored on the same images. val: train on CamVid's
# train split, score its val split. all: DIR/all/model.semapseg, trained on every image of the
# three drives (scripts/crf_by_drive.py then fits its CRF on the folds' held-out scores).
# inner (not run by default): each fold's inner pair (of --folds, with its --fold-args), where a
# choice for that fold is made inside its training drives: train on the larger of them, score
# the unary on the other (0001TP's fold: 0016E5 -> 0006R0; 0006R0's: 0016E5 -> 0001TP; 0016E5's:
# 0006R0 -> 0001TP).
# Each step replaces only its own folders; --folds (comma-separated drives) retrains only those
# folds and pools them with the others' folders as they are. TRAIN_ARGS go to every `semap
# train` (docs/results.md used `-- --normalise` for the forest, `-- --kind fcn --steps 3000
# --photometric 0` for the network's tables before 2026-12-25, `-- --kind fcn --steps 3000` since);
# --fold-args adds ARGS (one word list, quoted) to one fold's, for a choice made on that fold's
# own training drives.
# Needs ../shared/data/camvid and a built semap (build/release/app/semap, or $SEMAP).
set -euo pipefail
shopt -s nullglob
cd "$(dirname "$0")/.."

out=out/camvid_by_drive
crf_every=4
steps=folds,val,all
folds=0001TP,0006R0,0016E5
declare -A fold_args=()
train_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --crf-every) crf_every="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --folds) folds="$2"; shift 2 ;;
    --fold-args) fold_args[$2]="$3"; shift 3 ;;
    --) shift; train_args=("$@"); break ;;
    -h|--help) sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "camvid_by_drive.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
semap=${SEMAP:-build/release/app/semap}
camvid=../shared/data/camvid
[ -d "$camvid/train" ] || { echo "camvid_by_drive.sh: $camvid not found" >&2; exit 1; }
[ -x "$semap" ] || { echo "camvid_by_drive.sh: $semap not built" >&2; exit 1; }
for step in ${steps//,/ }; do
  case "$step" in folds|val|all|inner) ;; *) echo "camvid_by_drive.sh: unknown step $step" >&2; exit 2 ;; esac
done
step() { [[ ",$steps," == *",$1,"* ]]; }
# member WORD LIST...: whether WORD is one of LIST.
member() { local w=$1; shift; [[ " $* " == *" $w "* ]]; }
drives=(0001TP 0006R0 0016E5)
retrain=()
for d in ${folds//,/ }; do
  member "$d" "${drives[@]}" || { echo "camvid_by_drive.sh: unknown fold $d" >&2; exit 2; }
  member "$d" "${retrain[@]}" && { echo "camvid_by_drive.sh: fold $d given twice" >&2; exit 2; }
  retrain+=("$d")
done
for d in "${!fold_args[@]}"; do
  member "$d" "${retrain[@]}" || {
    echo "camvid_by_drive.sh: --fold-args $d: $d is not a fold to train (--folds)" >&2; exit 2; }
done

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

# train_label DIR TEST_DIR FOLD: `semap train` on DIR/train (TRAIN_ARGS and FOLD's --fold-args)
# into DIR/model.semapseg, then `semap label` on every image of TEST_DIR into DIR/unary.
train_label() {
  local f=$1 test=$2 extra=()
  read -r -a extra <<< "${fold_args[$3]:-}"
  "$semap" train --images "$f/train/images" --labels "$f/train/labels" --labelset camvid11 \
    --out "$f/model.semapseg" "${train_args[@]}" "${extra[@]}" > "$f/train.log" 2>&1
  "$semap" label "$test/images" --model "$f/model.semapseg" --out "$f/unary" > "$f/label.log" 2>&1
}

# fold NAME TEST_DIR TRAIN_DRIVES...: train, label every test image, CRF on every crf_every-th.
fold() {
  local name=$1 test=$2; shift 2
  local f=$out/$name
  train_label "$f" "$test" "$name"
  for crf in potts pn; do
    mkdir -p "$f/crf_images"
    for image in "$test/crf_images"/*.png; do ln -sf "$(realpath "$image")" "$f/crf_images/"; done
    "$semap" crf "$f/crf_images" --scores "$f/unary/scores" --labelset camvid11 --crf "$crf" \
      --model "$f/model.semapseg" --out "$f/$crf" > "$f/$crf.log" 2>&1
  done
}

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

run_folds() {
  # The folds kept must be complete, or the pooled scores would silently leave their drive out.
  for d in "${drives[@]}"; do
    if ! member "$d" "${retrain[@]}" && [ ! -d "$out/$d/unary/index" ]; then
      echo "camvid_by_drive.sh: $out/$d/unary/index is missing: add $d to --folds" >&2
      exit 1
    fi
  done
  for d in "${retrain[@]}"; do rm -rf "${out:?}/$d"; done
  rm -rf "$out/pooled" "$out/crf_search"  # crf_by_drive.py's searches were of the old folds
  for held in "${retrain[@]}"; do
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
  score unary unary all
  score unary_crf_images unary crf
  for crf in potts pn; do score "$crf" "$crf" crf; done
}
step folds && run_folds

if step inner; then
  declare -A inner_pair=([0001TP]="0016E5 0006R0" [0006R0]="0016E5 0001TP" [0016E5]="0006R0 0001TP")
  for held in "${retrain[@]}"; do
    read -r from to <<< "${inner_pair[$held]}"
    f=${out:?}/inner/$held
    rm -rf "$f"
    link_drives "$f/train" 1 "$from"
    link_drives "$f/test" 1 "$to"
    train_label "$f" "$f/test" "$held"
    echo "== inner pair of the $held fold: $from -> $to, unary"
    "$semap" eval-labels --labelset camvid11 --gt "$f/test/labels" --pred "$f/unary/index" \
      --out "$f/unary.json" | grep "global accuracy"
  done
fi

if step val; then
  rm -rf "$out/val"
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

if step all; then
  rm -rf "$out/all"
  link_drives "$out/all/train" 1 "${drives[@]}"
  echo "camvid_by_drive.sh: training on all drives ($(ls "$out/all/train/images" | wc -l) images)"
  "$semap" train --images "$out/all/train/images" --labels "$out/all/train/labels" \
    --labelset camvid11 --out "$out/all/model.semapseg" "${train_args[@]}" > "$out/all/train.log" 2>&1
fi
