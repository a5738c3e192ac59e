"""The JSON Schema of scenario files (scenarios/scenario.schema.json,
generated from the typed schema) against an independent validator, the
`jsonschema` package: every shipped scenario validates, and broken ones do
not, for the same reasons the loader gives."""

from __future__ import annotations

import json
import tomllib

import jsonschema
import pytest

import quatvo
from conftest import ROOT, SCENARIOS

SCHEMA = json.loads((SCENARIOS / "scenario.schema.json").read_text())
SHIPPED = sorted(
    [*(SCENARIOS / "paper").glob("*.toml"), *(SCENARIOS / "examples").glob("*.toml")]
    + [*(SCENARIOS / "campaigns").glob("base-*.toml")]
)


def test_the_schema_is_a_valid_draft_2020_12_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_scenario_validates_against_the_schema(path):
    assert len(SHIPPED) >= 20
    jsonschema.validate(tomllib.loads(path.read_text()), SCHEMA, jsonschema.Draft202012Validator)


@pytest.mark.parametrize(
    "change",
    [
        lambda s: s["time"].update(duraton_s=5.0),  # unknown key
        lambda s: s["aircraft"].update(position_n_m=[0.0, 0.0, -100.0, 1.0]),  # 4 of 3
        lambda s: s["avoidance"].update(decision="everything"),  # not a value
        lambda s: s["goal"].pop("speed_m_s"),  # required
    ],
)
def test_the_schema_and_the_loader_refuse_the_same_files(change):
    s = tomllib.loads((SCENARIOS / "examples" / "head-on.toml").read_text())
    change(s)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(s, SCHEMA, jsonschema.Draft202012Validator)
    with pytest.raises(quatvo.ScenarioError):
        quatvo.run(s)
