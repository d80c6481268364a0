#!/usr/bin/env bash
# `semap workflow` run by Snakemake, locally and on a one-node Slurm cluster on localhost
# (scripts/slurm_localhost.sh), against one `semap run` over the same frames (docs/scale.md):
#  - a 2-segment synthetic drive through `snakemake --profile profiles/local --cores 2`;
#  - the ground map's cells identical, the mesh's accuracy and completeness within 0.5 points;
#  - a finished segment is not redone, a lost one re-runs alone;
#  - a map area of that drive and the drive back (`synth --reverse`), merged from the drives'
#    projects, against one run over the area;
#  - the same workflow with `snakemake --profile profiles/slurm`, the same result.
# Exit 77 (skipped) without snakemake; the Slurm part is skipped, with a message, only when its
# daemons cannot start.
set -euo pipefail
SEMAP=$(realpath "$1")
REPO=$(cd "$(dirname "$0")/../.." && pwd)
if ! command -v snakemake >/dev/null; then
  echo "SKIP: snakemake is not installed (scripts/setup.sh --cluster)"
  exit 77
fi
WORK=$(mktemp -d)
chmod 755 "$WORK"  # munged wants every parent of its socket world-executable
CLUSTER="$WORK/cluster"
cleanup() {
  [ -d "$CLUSTER" ] && bash "$REPO/scripts/slurm_localhost.sh" stop "$CLUSTER" >/dev/null 2>&1
  rm -rf "$WORK"
}
trap cleanup EXIT
cd "$WORK"
quiet() { "$@" > "$WORK/last.log" 2>&1 || { tail -40 "$WORK/last.log"; return 1; }; }

# A 30-frame street at 620x188 (odometry needs the corners of half KITTI's resolution).
# The drive is named "00", as KITTI's sequences are: a name, not a number, in config.yaml.
quiet "$SEMAP" synth --frames 30 --width 620 --height 188 --out 00
quiet "$SEMAP" workflow 00 --out local --segment-frames 15 --overlap 4
grep -q 's001: \[15, 30\]' local/config.yaml
(cd local && quiet snakemake --profile profiles/local --cores 2)
test -f local/00/project.done

# The reference: one run over the whole drive on the same poses.
POSES=local/00/odometry/odometry/poses.txt
quiet "$SEMAP" run 00 --out single --poses "$POSES"
cmp local/00/project/groundmap/map_labels.png single/groundmap/map_labels.png
cmp local/00/project/depth/000014.pfm single/depth/000014.pfm
compare() {  # merged and single projects: the mesh within 0.5 points, every stage there
  python3 - "$1" "$2" <<'PY'
import json, sys
merged, single = (json.load(open(p + "/manifest.json"))["stages"] for p in sys.argv[1:])
assert set(merged) >= set(single) - {"odometry"}, (sorted(merged), sorted(single))
for key in ("accuracy_pct", "completeness_pct"):
    m, s = merged["fusion"]["summary"][key], single["fusion"]["summary"][key]
    assert abs(m - s) <= 0.5, (key, m, s)
    print(f"fusion {key}: merged {m}, single run {s}")
for key in ("global_pct", "top_down_pct", "observed_cells"):
    m, s = merged["groundmap"]["summary"][key], single["groundmap"]["summary"][key]
    assert m == s, (key, m, s)
PY
}
compare local/00/project single

# Resumable: as if segment s001's job had been killed (no .done, so no merge yet), the next
# run redoes that segment alone, then the merge; s000 is not redone.
stamp=$(stat -c %Y local/00/segments/s000/manifest.json)
rm local/00/segments/s001.done local/00/project.done
(cd local && snakemake --profile profiles/local --cores 2 > "$WORK/rerun.log" 2>&1)
grep -qE '^segment +1 ' "$WORK/rerun.log" || { cat "$WORK/rerun.log"; exit 1; }
grep -qE '^merge +1 ' "$WORK/rerun.log"
if grep -qE '^odometry' "$WORK/rerun.log"; then echo 'the odometry ran again'; exit 1; fi
[ "$(stat -c %Y local/00/segments/s000/manifest.json)" = "$stamp" ]
echo "local mode: merged = single run; a lost segment re-ran alone"

# A map area: the street and the drive back along it (`synth --reverse`: the same world, its
# poses in the same frame). Each drive runs on its own poses, then the two projects merge into
# the area, against one run over the area file.
quiet "$SEMAP" synth --frames 30 --width 620 --height 188 --reverse --out 00_back
quiet "$SEMAP" workflow 00 00_back --area street=00,00_back --out area --segment-frames 15 \
  --overlap 4
grep -q 'given_poses: true' area/config.yaml
(cd area && quiet snakemake --profile profiles/local --cores 2)
test -f area/areas/street/project.done
if grep -qE '^odometry' area/.snakemake/log/*.log; then echo 'an area drive ran odometry'; exit 1; fi
quiet "$SEMAP" run area/areas/street.json --out area_single
cmp area/areas/street/project/groundmap/map_labels.png area_single/groundmap/map_labels.png
cmp area/areas/street/project/depth/000029.pfm area_single/depth/000029.pfm
compare area/areas/street/project area_single
python3 - <<'PY'
import json
cells = {p: json.load(open(p + "/manifest.json"))["stages"]["groundmap"]["summary"]["observed_cells"]
         for p in ("area/00/project", "area/00_back/project", "area/areas/street/project")}
print("observed ground-map cells:", cells)
assert cells["area/areas/street/project"] > max(cells["area/00/project"], cells["area/00_back/project"])
PY
echo "area: the drives' projects merged = one run over the area"

# Slurm: a one-node cluster on localhost, the same workflow through sbatch.
# Local mode passed; a Slurm mode that cannot run makes the test a skip (77), not a pass.
if [ "$(id -u)" -ne 0 ] || ! command -v slurmctld >/dev/null; then
  echo "SKIP slurm mode: needs root and slurm-wlm (scripts/setup.sh --cluster)"
  exit 77
fi
if ! env_lines=$(bash "$REPO/scripts/slurm_localhost.sh" start "$CLUSTER" 2> "$WORK/slurm.log"); then
  echo "SKIP slurm mode: the Slurm daemons did not start:"
  tail -20 "$WORK/slurm.log"
  exit 77
fi
eval "$env_lines"
export USER=${USER:-root}  # snakemake's slurm executor reads it
quiet "$SEMAP" workflow 00 --out slurm --segment-frames 15 --overlap 4
(cd slurm && quiet snakemake --profile profiles/slurm --jobs 2)
test -f slurm/00/project.done
ls slurm/.snakemake/slurm_logs/rule_segment/*.log >/dev/null  # the jobs went through sbatch
cmp slurm/00/project/groundmap/map_labels.png single/groundmap/map_labels.png
compare slurm/00/project single
echo "slurm mode: merged = single run"
