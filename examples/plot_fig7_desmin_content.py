"""
# Fig 7 on a small fiber: stress against desmin content and placement

The paper's Fig 7 plots the fixed-end stress against the share of desmin links and where the
links sit. This example builds those runs with `fiber.design.Design`, the design the workflow
runs, from the smoke configuration on a 5 x 50 fiber activated for 1 s at 3 um, runs them and
draws the figure with the workflow's own figure function.
"""

# %%
# ## The design
#
# `merged_config` merges configuration files as `snakemake --configfile` does. The smoke
# configuration is the full design's DAG on a tiny mesh; here its mesh, activation time and
# desmin fractions are set to show the effect in seconds.
from pathlib import Path

from fiber.design import Design, merged_config
from fiber.studies.batch import run_many
from fiber.studies.paper import figures

# the repository's config/ folder, from its root or any folder below it
here = Path.cwd()
CONFIG = next(d / "config" for d in (here, *here.parents)
              if (d / "config").is_dir())

config = merged_config(CONFIG / "config.yaml", CONFIG / "smoke.yaml")
config["model"] = {"n_myofibrils": 5, "n_sarcomeres": 50}
config["protocols"]["fixed_end"]["activation_duration_s"] = 1.0
config["fixed_end"]["seeds"] = 3
config["desmin_study"].update(fractions=[0.01, 0.1, 0.5], seeds=3)
design = Design(config)
specs = design.specs("fixed-end", "desmin")
print(len(specs), "runs")

# %%
# ## The runs
#
# `run_many` runs the specs in parallel and reduces each to the workflow's tidy tables. The
# same specs under `snakemake` write the files `design.runs` names, bit for bit. The
# attenuation is the share of the null's stress deficit the desmin restores (0 null, 1 wild
# type).
tables = run_many(specs, progress=False)
summary = tables["desmin_summary"]
columns = ["placement", "desmin_percent", "mean_kPa", "sd_kPa", "attenuation"]
print(summary[columns].round(3).to_string(index=False))

# %%
# ## The figure
#
# `figures.fig7` is the function the workflow's figure rule calls. 0 % is the desmin-null
# fiber, 100 % the wild type; the star is exactly the links of the two ECM interfaces.
style = config["figures"]["common"] | config["figures"]["fig7"]
fig = figures.fig7(summary, style=style | {"width_in": 5.0, "height_in": 3.6})
