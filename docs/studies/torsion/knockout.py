#!/usr/bin/env python3
"""Do the torsion arm's winners use their hinges? Each final winner that has hinges is measured
alone (`stickyfeet speed`, 2,000 steps, as the study measures it) as it evolved and with its
hinges taken out. Usage, from the repository, after the study:

    python3 docs/studies/torsion/knockout.py runs/study

(the study's --out folder). Prints one row per winner and writes nothing else."""
import csv, json, os, subprocess, sys, tempfile

study = sys.argv[1] if len(sys.argv) > 1 else "runs/study"
exe = os.environ.get("STICKYFEET", "target/release/stickyfeet")
ENUMS = {"senses", "target"}


def ron(v, key=None):
    if isinstance(v, dict):
        return "(" + ", ".join(f"{k}: {ron(x, k)}" for k, x in v.items() if x is not None) + ")"
    if isinstance(v, list):
        return "[" + ", ".join(ron(x) for x in v) + "]"
    if isinstance(v, str):
        return v if key in ENUMS else json.dumps(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def speed(body, folder, name):
    path = os.path.join(folder, name + ".ron")
    with open(path, "w") as f:
        f.write(ron(body))
    out = subprocess.run([exe, "speed", path], capture_output=True, text=True, check=True).stdout
    rows = list(csv.DictReader(out.splitlines(), delimiter="\t"))
    return float(rows[0]["speed"])


winners = [w for w in csv.DictReader(open(os.path.join(study, "winners.csv")))
           if w["arm"] == "study_torsion" and int(w["hinges"]) > 0]
print("seed,type,hinges,speed_with,speed_without")
with tempfile.TemporaryDirectory() as tmp:
    for w in winners:
        run = os.path.join(study, "study_torsion", "runs", "seed_%04d" % int(w["seed"]))
        last = sorted(os.listdir(os.path.join(run, "checkpoints")))[-1]
        cp = json.load(open(os.path.join(run, "checkpoints", last)))
        body = cp["types"][w["type"]]["description"]
        body["name"] = w["name"]
        with_ = speed(body, tmp, "with")
        bare = dict(body)
        bare.pop("hinges")
        without = speed(bare, tmp, "without")
        print(f"{w['seed']},{w['type']},{w['hinges']},{with_:.3f},{without:.3f}")
