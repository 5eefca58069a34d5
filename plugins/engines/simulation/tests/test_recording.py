"""Recordings cost what they must: an MP4 is streamed to the encoder (nothing kept, the file
appears whole under its name only when finished), the video's arms are coarse copies of their
meshes, and the execution report beside a recording never replaces a plan file."""
from __future__ import annotations

import json

import numpy as np
import pytest
from setplan_sim.camera import _coarse_mesh, _VideoWriter
from setplan_sim.executor import REPORT_SUFFIX, SimExecutor


def test_a_video_is_streamed_and_appears_whole_only_when_closed(tmp_path):
    import imageio_ffmpeg
    path = tmp_path / "run.mp4"
    w = _VideoWriter(str(path), 10.0)
    rng = np.random.default_rng(0)
    for _ in range(7):
        w.write(rng.integers(0, 255, (240, 320, 3), dtype=np.uint8))
    assert not path.exists() and (tmp_path / "run.mp4.part").exists()
    w.close()
    assert path.exists() and not (tmp_path / "run.mp4.part").exists()
    assert imageio_ffmpeg.count_frames_and_secs(str(path))[0] == 7


def test_a_dropped_video_leaves_nothing(tmp_path):
    w = _VideoWriter(str(tmp_path / "x.mp4"), 10.0)
    w.write(np.zeros((48, 64, 3), np.uint8))
    w.close(keep=False)
    assert list(tmp_path.iterdir()) == []


def test_coarse_meshes_keep_the_shape_with_far_fewer_triangles():
    # a finely tessellated 10 cm square plate (20k triangles)
    n = 101
    xs, ys = np.meshgrid(np.linspace(0, 0.1, n), np.linspace(0, 0.1, n))
    v = np.stack([xs.ravel(), ys.ravel(), np.zeros(n * n)], axis=1)
    idx = np.arange(n * n).reshape(n, n)
    f = np.concatenate([np.stack([idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[:-1, 1:].ravel()], 1),
                        np.stack([idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()], 1)])
    cv, cf, cn = _coarse_mesh(v.astype(np.float32), f.astype(np.uint32), cell=0.015)
    assert len(cf) < len(f) / 50
    assert cv.min(axis=0)[:2] == pytest.approx([0, 0], abs=0.01) and cv.max(axis=0)[:2] == pytest.approx([0.1, 0.1], abs=0.01)
    assert np.allclose(np.linalg.norm(cn, axis=1), 1.0, atol=1e-5)
    assert _coarse_mesh(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32)) is None


def test_the_report_beside_a_recording_is_not_the_plan_file_and_replaces_none(tmp_path):
    assert REPORT_SUFFIX == ".execution.json"
    (tmp_path / "run.json").write_text(json.dumps({"plan": []}))          # --json run.json: untouched
    (tmp_path / f"run{REPORT_SUFFIX}").write_text(json.dumps({"schema_version": 1, "plan": []}))
    with pytest.raises(ValueError, match=r"run\.execution\.json exists and is not an execution report"):
        SimExecutor(None, record=str(tmp_path / "run.mp4"))
