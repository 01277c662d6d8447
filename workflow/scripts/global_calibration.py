"""Joint calibration (fiber.studies.global_sensitivity.calibration): propose a set, simulate it beside the default."""

import json
import logging
import sys
from pathlib import Path

import pandas as pd
from joblib import Parallel, delayed

from fiber.studies.global_sensitivity import GlobalStudy, calibration
from fiber.studies.global_sensitivity.evaluate import evaluate_point, verdict_columns
from fiber.studies.paper.aggregate import write_table

snakemake = globals()["snakemake"]  # injected by Snakemake's script directive
logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(snakemake.log[0], "a")

study = GlobalStudy(snakemake.config, out_dir=snakemake.params.out_dir)
parts = [pd.read_parquet(snakemake.input.morris_points).assign(stage="morris")]
if "sobol_points" in snakemake.input.keys():
    parts.append(pd.read_parquet(snakemake.input.sobol_points).assign(stage="sobol"))
points = pd.concat(parts, ignore_index=True)
factors = json.loads(Path(snakemake.input.selected).read_text())["factors"]

proposal = calibration.propose(study, points, factors, seed=study.calibration["seed"])
logging.info("proposal %s", proposal)
seeds = list(range(1, study.calibration["seeds"] + 1))
sets = {"default": study.points("default")[0].overrides, "calibrated": proposal["overrides"]}
sets.update({c["name"]: c["overrides"] for c in calibration.candidates(points, calibration.n_candidates(study))})
results = Parallel(n_jobs=snakemake.threads)(
    delayed(evaluate_point)(over, seeds, study.fixed_end, study.passive, study.integrator)
    for over in sets.values())
rows = []
for (name, over), r in zip(sets.items(), results):
    rows.append({"set": name, "seeds": len(seeds), "error": r.error or "", "wall_s": r.wall_s,
                 "overrides": json.dumps(over, sort_keys=True), **r.outputs, **verdict_columns(r.verdicts)})
    logging.info("%s: %s %s", name, r.outputs, r.verdicts)
write_table(pd.DataFrame(rows), Path(snakemake.output.checked).with_suffix(""))
summary = calibration.sampled(points)
out = {"proposal": proposal, "sampled_points": summary["n"], "failed_points": summary["failed"],
       "plausible_points": summary["n_plausible"],
       "findings": summary["findings"].to_dict(orient="records"),
       "joint": summary["joint"].to_dict(orient="records"),
       "structural": calibration.structural_effects(points).to_dict(orient="records")}
tmp = Path(snakemake.output.summary).with_suffix(".tmp")
tmp.write_text(json.dumps(out, indent=1, default=str) + "\n")
tmp.replace(snakemake.output.summary)
