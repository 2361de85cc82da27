"""The overlay video: drawn on the frames kept while tracking, or (past the memory budget) decoded again."""

from __future__ import annotations

import threading
from pathlib import Path

import cv2
import numpy as np
import pytest

from thunnus.video.camera import CameraSpec
from thunnus.video.overlay import overlay_region, overlay_scale, write_overlay_video
from thunnus.video.render import render_video, synthetic_result
from thunnus.video.source import FrameStore, open_source
from thunnus.video.tracking import track_source


def _frames(path: Path) -> list[np.ndarray]:
    capture = cv2.VideoCapture(str(path))
    out = []
    while True:
        ok, frame = capture.read()
        if not ok:
            break
        out.append(frame)
    capture.release()
    return out


def test_kept_frames_and_decoding_again_give_the_same_overlay(tmp_path: Path) -> None:
    spec = CameraSpec(width_px=360, height_px=240)
    render_video(synthetic_result(1.0, start_xy_m=(1.0, 0.3)), tmp_path / "in.mp4", spec)
    source = open_source(tmp_path / "in.mp4")
    kept = FrameStore(overlay_scale(360))
    track = track_source(source, keep=kept)
    assert kept.complete and len(kept.frames) == len(track.frame)
    tiny = FrameStore(overlay_scale(360), budget_bytes=1000)
    track_source(source, keep=tiny)
    assert not tiny.complete and tiny.frames == []  # over its budget it keeps nothing
    write_overlay_video(source, track, tmp_path / "kept.mp4", frames=kept)
    write_overlay_video(source, track, tmp_path / "again.mp4", frames=tiny)
    a, b = _frames(tmp_path / "kept.mp4"), _frames(tmp_path / "again.mp4")
    assert len(a) == len(b) == len(track.frame)
    scale = overlay_scale(360)
    assert scale == pytest.approx(320 / 360)  # at least 320 px wide before the crop
    x0, y0, x1, y1 = overlay_region(track, 360, 240, scale)
    # the region holds every found landmark with a margin, and keeps the label readable
    for marks in (track.nose, track.mid, track.tail):
        found = marks[track.found]
        assert (found[:, 0] >= x0 + 20).all() and (found[:, 0] <= x1 - 20).all()
        assert (found[:, 1] >= y0 + 20).all() and (found[:, 1] <= y1 - 20).all()
    assert (x1 - x0) * scale >= 239 and (y1 - y0) * scale >= 119
    assert a[0].shape == b[0].shape and a[0].shape[1] == round((x1 - x0) * scale)
    assert a[0].shape[0] > round((y1 - y0) * scale)  # the picture, and the key under it
    # the same picture, grey kept copies against colour decoded again (the renderer's scene is nearly grey)
    diff = np.abs(cv2.cvtColor(a[10], cv2.COLOR_BGR2GRAY).astype(int) - cv2.cvtColor(b[10], cv2.COLOR_BGR2GRAY))
    assert np.median(diff) < 6
    # the landmarks are drawn: the nose's red near the tracked nose
    nose = (track.nose[10] - (x0, y0)) * scale
    x, y = int(round(nose[0])), int(round(nose[1]))
    patch = a[10][max(y - 3, 0) : y + 4, max(x - 3, 0) : x + 4].reshape(-1, 3).astype(int)
    assert np.any((patch[:, 2] > 150) & (patch[:, 0] < 120))  # BGR: red high, blue low


def test_overlay_job_in_a_worker_process_writes_the_same_video(tmp_path: Path) -> None:
    """The overlay drawn and encoded by a forked worker (``fork=True``), frame for frame the same
    video as written in this process; a failure in the worker comes back as one line naming the file."""
    import sys

    import pytest

    from thunnus.errors import InputFileError
    from thunnus.video.overlay import OverlayJob

    spec = CameraSpec(width_px=360, height_px=240)
    render_video(synthetic_result(1.0, start_xy_m=(1.0, 0.3)), tmp_path / "in.mp4", spec)
    source = open_source(tmp_path / "in.mp4")
    kept = FrameStore(overlay_scale(360))
    track = track_source(source, keep=kept)
    with OverlayJob(source, track, tmp_path / "worker.mp4", frames=kept, fork=True) as job:
        # forked only where it is safe: Linux, and no other Python thread in this process (a thread left
        # by an earlier test of the session, e.g. a Dask cluster's, makes it write in process instead)
        assert job.forked == (sys.platform.startswith("linux") and threading.active_count() == 1)
        job.wait()
    write_overlay_video(source, track, tmp_path / "inline.mp4", frames=kept)
    a, b = _frames(tmp_path / "worker.mp4"), _frames(tmp_path / "inline.mp4")
    assert len(a) == len(b) == len(track.frame)
    assert max(int(np.abs(x.astype(int) - y).max()) for x, y in zip(a, b)) == 0
    bad = tmp_path / "no such folder" / "overlay.mp4"
    with OverlayJob(source, track, bad, frames=kept, fork=True) as job, pytest.raises(InputFileError) as err:
        job.wait()
    assert str(bad) in str(err.value) and "\n" not in str(err.value)
    assert not bad.parent.exists()


def test_a_stuck_overlay_worker_is_stopped_and_the_overlay_written_here(tmp_path: Path, monkeypatch) -> None:
    import sys
    import time

    import pytest

    from thunnus.video.overlay import OverlayJob

    if not sys.platform.startswith("linux"):
        pytest.skip("the overlay worker is forked on Linux only")
    spec = CameraSpec(width_px=360, height_px=240)
    render_video(synthetic_result(0.5, start_xy_m=(1.0, 0.3)), tmp_path / "in.mp4", spec)
    source = open_source(tmp_path / "in.mp4")
    kept = FrameStore(overlay_scale(360))
    track = track_source(source, keep=kept)
    original = OverlayJob._write

    def stuck(self, progress=None):  # the worker (given a progress report) never reports
        if progress is not None:
            time.sleep(600)
        original(self)

    monkeypatch.setattr(OverlayJob, "_write", stuck)
    monkeypatch.setattr(OverlayJob, "STALL_S", 0.5)
    started = time.perf_counter()
    with OverlayJob(source, track, tmp_path / "overlay.mp4", frames=kept, fork=True) as job:
        assert job.forked == (threading.active_count() == 1)  # see the test above
        job.wait()
    assert time.perf_counter() - started < 60
    assert len(_frames(tmp_path / "overlay.mp4")) == len(track.frame)


def test_overlay_job_in_a_background_thread_writes_the_same_video_and_reports_failures(tmp_path: Path) -> None:
    """The default job (a background thread): frame for frame the video written inline; a failure in the
    thread comes back from wait() as one line naming the file; cancel() leaves no thread running."""
    import time

    import pytest

    from thunnus.errors import InputFileError
    from thunnus.video.overlay import OverlayJob

    spec = CameraSpec(width_px=360, height_px=240)
    render_video(synthetic_result(1.0, start_xy_m=(1.0, 0.3)), tmp_path / "in.mp4", spec)
    source = open_source(tmp_path / "in.mp4")
    kept = FrameStore(overlay_scale(360))
    track = track_source(source, keep=kept)
    before = threading.active_count()
    with OverlayJob(source, track, tmp_path / "thread.mp4", frames=kept) as job:
        assert not job.forked
        assert any(t.name == "thunnus-overlay" for t in threading.enumerate())
        assert job.wait() == tmp_path / "thread.mp4"
    write_overlay_video(source, track, tmp_path / "inline.mp4", frames=kept)
    a, b = _frames(tmp_path / "thread.mp4"), _frames(tmp_path / "inline.mp4")
    assert len(a) == len(b) == len(track.frame)
    assert max(int(np.abs(x.astype(int) - y).max()) for x, y in zip(a, b)) == 0

    bad = tmp_path / "no such folder" / "overlay.mp4"
    with OverlayJob(source, track, bad, frames=kept) as job, pytest.raises(InputFileError) as err:
        job.wait()
    assert str(bad) in str(err.value) and "\n" not in str(err.value)

    # cancelled straight after starting (as on Ctrl-C while the tables are written): no thread of the
    # job is left running
    started = time.perf_counter()
    with OverlayJob(source, track, tmp_path / "cancelled.mp4", frames=kept) as job:
        job.cancel()
    assert time.perf_counter() - started < 30
    assert not any(t.name == "thunnus-overlay" for t in threading.enumerate())
    assert threading.active_count() <= before


def test_the_overlay_region_is_the_whole_frame_when_nothing_was_found_and_stays_inside_it(tmp_path: Path) -> None:
    import dataclasses

    spec = CameraSpec(width_px=360, height_px=240)
    render_video(synthetic_result(1.0, start_xy_m=(1.0, 0.3)), tmp_path / "in.mp4", spec)
    track = track_source(open_source(tmp_path / "in.mp4"))
    nothing = dataclasses.replace(track, found=np.zeros_like(track.found))
    assert overlay_region(nothing, 360, 240) == (0, 0, 360, 240)
    # a fish at the frame's edge: the region is clipped to the frame, still at least 240 x 120
    for scale in (1.0, 0.5):
        x0, y0, x1, y1 = overlay_region(track, 360, 240, scale)
        assert 0 <= x0 < x1 <= 360 and 0 <= y0 < y1 <= 240
        assert (x1 - x0) * scale >= min(239, 360 * scale) and (y1 - y0) * scale >= min(119, 240 * scale)
        assert round(x0 * scale) % 2 == 0 and round(y0 * scale) % 2 == 0
