#!/usr/bin/env python3
"""The image CRF's parameters chosen per held-out drive on the other drives only.

    scripts/crf_by_drive.py [--out DIR] [--crf pn|potts] [--objective miou|keep-class-average]

Runs on the folds of scripts/camvid_by_drive.sh (DIR, default out/camvid_by_drive): each fold
holds its model, its unary scores and the CRF images of its held-out drive. For each held-out
drive F, a coordinate search (one pass over theta_p, theta_v, the two P^N weights, the P^N
truncation and the class weighting, in that order, from `semap crf`'s defaults) maximises, on
the CRF images of the two other drives, each labelled with the scores of its own fold (a model
that never saw it), the CRF's mean IoU (miou) or its global accuracy among the settings whose
class average is at least the unary's (keep-class-average; while no setting tried keeps it, the
highest class average wins). F's images are then labelled with the parameters
chosen for F, and the three drives are pooled and scored by drive. No image of F takes part in
choosing F's parameters, which are F's model's own: they are saved in DIR/F/model.semapseg
(`semap set-crf`), and F's images are labelled through them (`semap crf --model`, no CRF
options). Writes DIR/crf_search/<F>_<objective>.json (the search) and
DIR/crf_search/pooled_<objective>_eval.json (the pooled figures, by drive). When DIR/all holds
the model trained on all three drives (camvid_by_drive.sh's step all), the same search then
runs on the CRF images of all three drives, each with its own fold's scores, and its choice is
saved in DIR/all/model.semapseg (DIR/crf_search/all_<objective>.json). Needs a built semap
(build/release/app/semap, or $SEMAP).
"""
import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

DRIVES = ["0001TP", "0006R0", "0016E5"]
DEFAULTS = {"theta-p": 0.5, "theta-v": 4.0, "pn-theta-p": 0.2, "pn-theta-v": 0.5,
            "pn-truncation": 0.1, "class-weighting": 1.5}
# Each list reaches beyond the values the fits on unjittered scores chose. On scores where no
# setting keeps the unary's class average, keep-class-average's fallback still ends at the weakest
# corner (theta_v 0.5, P^N 0.05 and 0.125, truncation 0.4). theta_p stops at 0, no spatial term.
GRID = {"theta-p": [0, 0.25, 0.5, 1], "theta-v": [0.5, 1, 2, 4, 8, 16],
        "pn-theta-p": [0.05, 0.1, 0.2, 0.4], "pn-theta-v": [0.125, 0.25, 0.5, 1],
        "pn-truncation": [0.05, 0.1, 0.2, 0.4], "class-weighting": [0, 1, 1.5, 2, 3, 4, 6]}
POTTS_ONLY = ["theta-p", "theta-v", "class-weighting"]


def run(cmd):
    result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.exit("crf_by_drive.py: %s failed:\n%s" % (" ".join(map(str, cmd)), result.stdout))


def key(params):
    return ",".join("%s=%g" % (k, params[k]) for k in sorted(params))


class Search:
    def __init__(self, semap, out, crf, objective):
        self.semap, self.out, self.crf, self.objective = semap, out, crf, objective
        self.work = out / "crf_search"
        # (drive, key) -> folder of index PNGs, kept across runs of the script.
        self.index = self.work / "runs" / "index.json"
        self.labelled = json.loads(self.index.read_text()) if self.index.exists() else {}

    def crf_command(self, drive, dest):
        fold = self.out / drive
        return [self.semap, "crf", fold / "crf_images", "--scores", fold / "unary" / "scores",
                "--labelset", "camvid11", "--crf", self.crf, "--model", fold / "model.semapseg",
                "--out", dest]

    def label(self, drive, params):
        """The CRF on `drive`'s CRF images with its own fold's scores; cached by parameters.
        params None: the unary's own labels; "model": the parameters saved in the fold's model
        (not cached)."""
        if params is None:
            return self.out / drive / "unary" / "index"
        if params == "model":
            dest = self.work / "runs" / drive / ("model_" + self.objective)
            run(self.crf_command(drive, dest))
            return dest / "index"
        k = drive + ":" + self.crf + ":" + key(params)
        if k not in self.labelled:
            dest = self.work / "runs" / drive / str(len(self.labelled))
            cmd = self.crf_command(drive, dest)
            for name, value in params.items():
                cmd += ["--" + name, str(value)]
            run(cmd)
            self.labelled[k] = str(dest / "index")
            self.index.write_text(json.dumps(self.labelled, indent=1))
        return Path(self.labelled[k])

    def save(self, held, params):
        """Saves the parameters chosen without `held` in its fold's model (held "all": those
        chosen on every drive, in the model trained on all of them)."""
        inner = [d for d in DRIVES if d != held]
        on = ("the held-out scores of drives %s, %s and %s (each fold's own)" % tuple(inner)
              if held == "all" else "drives %s and %s" % tuple(inner))
        cmd = [self.semap, "set-crf", self.out / held / "model.semapseg", "--crf", self.crf,
               "--fitted-on", "scripts/crf_by_drive.py --objective %s: coordinate search on %s"
               % (self.objective, on)]
        for name, value in params.items():
            cmd += ["--" + name, str(value)]
        run(cmd)

    def score(self, params_by_drive, name, by_drive=False):
        """eval-labels' figures over the CRF images of the drives, each with its parameters."""
        pred, gt = self.work / "pool" / name / "pred", self.work / "pool" / name / "gt"
        for folder in (pred, gt):
            folder.mkdir(parents=True, exist_ok=True)
            for old in folder.iterdir():
                old.unlink()
        for drive, params in params_by_drive.items():
            labelled = self.label(drive, params)
            for crf_image in (self.out / drive / "crf_images").glob("*.png"):
                image = labelled / crf_image.name
                (pred / image.name).symlink_to(image.resolve())
                label = self.out / drive / "test" / "labels" / image.name
                (gt / image.name).symlink_to(label.resolve())
        result = self.work / (name + "_eval.json")
        cmd = [self.semap, "eval-labels", "--labelset", "camvid11", "--gt", gt, "--pred", pred,
               "--out", result] + (["--by-drive"] if by_drive else [])
        run(cmd)
        return json.loads(result.read_text())

    def fit(self, held):
        """One coordinate-search pass on the drives other than `held` ("all": on every one)."""
        inner = [d for d in DRIVES if d != held]
        params = dict(DEFAULTS) if self.crf == "pn" else {k: DEFAULTS[k] for k in POTTS_ONLY}
        trace = []
        unary = self.score({d: None for d in inner}, held)["summary"]

        def objective(p):
            s = self.score({d: p for d in inner}, held)["summary"]
            trace.append({"params": p, "global": s["global_accuracy"],
                          "class_average": s["class_average_recall"], "mean_iou": s["mean_iou"]})
            if self.objective == "miou":
                return s["mean_iou"]
            keeps = s["class_average_recall"] >= unary["class_average_recall"]
            return s["global_accuracy"] if keeps else s["class_average_recall"] - 1

        best = objective(params)
        for name in params:
            for value in GRID[name]:
                if value == params[name]:
                    continue
                trial = dict(params, **{name: value})
                value_of_trial = objective(trial)
                if value_of_trial > best:
                    best, params = value_of_trial, trial
            print("crf_by_drive.py: %s: %s = %g (inner %s %.4f)" %
                  ("all drives" if held == "all" else held + " held out", name, params[name],
                   self.objective, best), flush=True)
        return params, {"unary": unary, "trace": trace}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/camvid_by_drive", type=Path)
    parser.add_argument("--crf", default="pn", choices=["pn", "potts"])
    parser.add_argument("--objective", default="miou", choices=["miou", "keep-class-average"])
    args = parser.parse_args()
    os.chdir(Path(__file__).resolve().parent.parent)
    semap = os.environ.get("SEMAP", "build/release/app/semap")
    for drive in DRIVES:
        if not (args.out / drive / "unary" / "scores").is_dir():
            sys.exit("crf_by_drive.py: %s has no fold %s (run scripts/camvid_by_drive.sh)" %
                     (args.out, drive))
    search = Search(semap, args.out, args.crf, args.objective)
    chosen = {}
    for held in DRIVES:
        params, trace = search.fit(held)
        chosen[held] = params
        search.save(held, params)
        (search.work / ("%s_%s.json" % (held, args.objective))).write_text(
            json.dumps({"held_out": held, "chosen": params, **trace}, indent=1))
    # Each drive labelled with the parameters chosen without it (saved in its model), pooled.
    summary = search.score({d: "model" for d in DRIVES}, "pooled_" + args.objective,
                           by_drive=True)["summary"]
    for held in DRIVES:
        print("crf_by_drive.py: %s held out: %s" % (held, key(chosen[held])))
    print("crf_by_drive.py: pooled held out: global %.1f %%, class average %.1f %%, "
          "mean IoU %.1f %%" % (100 * summary["global_accuracy"],
                                100 * summary["class_average_recall"],
                                100 * summary["mean_iou"]))
    # The model of all drives: the same search on every drive's held-out scores.
    if (args.out / "all" / "model.semapseg").exists():
        params, trace = search.fit("all")
        search.save("all", params)
        (search.work / ("all_%s.json" % args.objective)).write_text(
            json.dumps({"held_out": None, "chosen": params, **trace}, indent=1))
        print("crf_by_drive.py: the model of all drives: %s" % key(params))


if __name__ == "__main__":
    main()
