"""quatvo.rerun: the .rrd is written and reads back with rerun's own reader,
with the logged positions."""

from __future__ import annotations

import numpy as np
import pytest

import quatvo
from conftest import SCENARIOS

rr = pytest.importorskip("rerun")
import quatvo.rerun  # noqa: E402


def test_a_run_reads_back_from_its_rrd(tmp_path):
    result = quatvo.run(SCENARIOS / "examples" / "two-uavs-head-on.toml")
    path = tmp_path / "run.rrd"
    quatvo.rerun.log_run(result, path)
    assert path.stat().st_size > 0
    chunks = rr.chunk.RrdReader(path).stream().to_chunks()
    entities = {c.entity_path for c in chunks}
    for name in result.uavs:
        for part in ("path", "position", "vo_cone", "v_avo"):
            assert f"/world/uavs/{name}/{part}" in entities, (name, part)
    assert f"/world/uavs/{result.uavs[1]}/protected" in entities
    # The positions read back are the trajectory's (rerun stores f32).
    name = result.uavs[0]
    got = []
    for c in chunks:
        if c.entity_path == f"/world/uavs/{name}/position":
            batch = c.to_record_batch()
            col = [f for f in batch.schema.names if f.endswith("positions")][0]
            got.extend(batch.column(col).to_pylist())
    got = np.array([p[0] for p in got])
    tr = result.trajectory
    want = np.column_stack([tr["x_n_m"], tr["y_n_m"], tr["z_n_m"]])
    assert got.shape == want.shape
    assert np.allclose(got, want, rtol=1e-6, atol=1e-3)
    # The avoidance was logged while avoiding: some cones are drawn.
    assert any(result.guidance["mode_y"])


def test_an_obstacle_run_logs_the_protected_spheres(tmp_path):
    result = quatvo.run(SCENARIOS / "examples" / "head-on.toml")
    path = tmp_path / "head-on.rrd"
    quatvo.rerun.log_run(result, path)
    entities = {c.entity_path for c in rr.chunk.RrdReader(path).stream().to_chunks()}
    assert "/world/obstacles/0/protected" in entities
    assert "/world/obstacles/0" in entities
