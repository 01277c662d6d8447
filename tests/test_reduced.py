"""A page made from a smoke or reduced configuration says so under its title."""

from pathlib import Path

import pytest
import yaml

from fiber.studies.reduced import CONFIG_KEY, notice, with_notice

CONFIGS = Path(__file__).resolve().parents[1] / "config"
# the configs that cut their study's design, and those that are the design (or enlarge it)
REDUCED = ["smoke", "global_smoke", "eccentric_smoke", "scale_smoke", "scale_reduced", "pinned"]
FULL = ["config", "global", "global_paper_mesh", "scale", "eccentric"]


def test_a_full_configuration_leaves_the_page_as_it_is():
    page = "# Validation\n\n7 pass, 17 fail.\n"
    assert with_notice(page, None) == with_notice(page, "") == page


def test_the_notice_comes_under_the_title_and_names_the_cut():
    page = with_notice("# Validation\n\n7 pass, 17 fail.\n", "a 4 x 20 mesh")
    title, blank, note, blank2, first = page.splitlines()[:5]
    assert (title, blank, blank2, first) == ("# Validation", "", "", "7 pass, 17 fail.")
    assert note == notice("a 4 x 20 mesh").strip() and "a 4 x 20 mesh" in note


def test_a_page_without_a_title_gets_the_notice_at_its_top():
    assert with_notice("| a | b |\n", "2 seeds").startswith(notice("2 seeds") + "\n| a | b |")


@pytest.mark.parametrize("name", REDUCED + FULL)
def test_every_reduced_configuration_declares_itself(name):
    config = yaml.safe_load((CONFIGS / f"{name}.yaml").read_text())
    assert bool(config.get(CONFIG_KEY)) == (name in REDUCED)


def test_every_configuration_is_classified():
    assert sorted(p.stem for p in CONFIGS.glob("*.yaml")) == sorted(REDUCED + FULL)
