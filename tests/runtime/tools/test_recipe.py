"""The recipe page "your vehicle differs": its commands are the tool's, and they run and answer."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from runtime.sim import scenario as scn
from runtime.tools import recipe

PAGE = Path(__file__).resolve().parents[3] / "docs" / "howto" / "your-vehicle.md"


def test_the_page_shows_the_recipe_s_commands_and_at_most_five() -> None:
    shown = re.findall(r"```sh\n(.*?)\n```", PAGE.read_text(), flags=re.S)
    assert shown == [recipe.shown(a) for a in recipe.commands()]
    assert len(shown) <= 5 and all(c.count("--set") == len(recipe.CHANGE) for c in shown)


@pytest.mark.slow  # four campaigns and a tuning, twice (the commands and the script): `make test-slow`
def test_the_recipe_runs_and_each_step_answers_its_question(tmp_path: Path) -> None:
    outputs = recipe.run(tmp_path, small=True)
    said = recipe.answers(tmp_path)
    assert len(outputs) == len(said) == len(recipe.STEPS)
    assert outputs[0][0].startswith("neso: ") and "/20 passed" in outputs[0][0]  # the tests' size, not the spec's
    assert said[0].startswith(("Yes: ", "No: ")) and "of 20 runs" in said[0]
    assert "`cleared`" in said[1] and (tmp_path / "results" / "tuned" / "tuned.toml").is_file()
    assert said[3].startswith(("Fly it: ", "Not yet: ")) and "on 20 new samples" in said[3]
    tuned = scn.to_document(scn.load(tmp_path / "results" / "tuned" / "tuned.toml"))
    assert tuned["plant"]["rudder_scale"] == 0.7 and tuned["actuator"]["tau_s"] == [0.02] * 3  # of your vehicle
    script, _ = recipe.run_script(tmp_path, small=True)
    mine = json.loads((tmp_path / "results" / "mine" / "summary.json").read_text())["controllers"]["neso"]
    assert f"the paper's controller: {mine['passed']}/{mine['runs']}," in script  # the API flew the same runs
    check = json.loads((tmp_path / "results" / "check" / "variants.json").read_text())["variants"]
    for v in check:
        assert f"new samples, {v['variant']}: {v['passed']}/{v['runs']}," in script, (v, script)
    page = recipe.page(outputs, said, "now", "this machine", (script, 1.0))
    assert page.startswith(recipe.TITLE) and page.count("```sh") == len(recipe.STEPS)
    assert "```python" in page and script in page
