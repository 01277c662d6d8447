"""
# Fig 4 on a small fiber: Z-disk stagger in passive stretch

The paper's Fig 4 shows how far neighbouring myofibrils' Z-disks drift apart while a passive
fiber is stretched from 2.2 to 5 um, with and without desmin. This example builds the passive
runs of the design on a 5 x 50 fiber, runs them and draws the workflow's Fig 4.
"""

# %%
# ## The design and the runs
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
config["passive"]["seeds"] = 3
config["fixed_end"]["seeds"] = 3
design = Design(config)
tables = run_many(design.specs("passive"), progress=False)

# %%
# ## The stagger as the fiber lengthens
#
# Mean Z-disk stagger over seeds at each sampled mean sarcomere length, and Welch's p of the
# difference: without desmin the myofibrils slide against each other, with it they stay in
# register.
stats = tables["passive_stagger_stats"]
columns = ["mean_sl_um", "mean_wt", "mean_null", "p_value"]
every_8th = stats[columns].iloc[::8]
print(every_8th.to_string(index=False, float_format="{:.3g}".format))

# %%
# ## The figure
#
# (A) mean stagger against mean SL, (B) the stagger of each Z-disk at the end of the
# stretch: zero at the tendons, largest mid-fiber.
style = config["figures"]["common"] | config["figures"]["fig4"]
fig = figures.fig4(stats, tables["passive_zdisk_stats"], style=style)
