"""Acceptance on real footage nobody here made: a larval zebrafish filmed from above.

``../shared/reference/videos/larval_zebrafish_free_swim_210x80_ffv1.avi`` (the stytra project's
example, GPL-3.0-or-later; it stays in shared data and is never copied into this repository): 385
frames of 210 x 80 px, lossless FFV1, about 100 frames/s. The fish rests, swims a bout to the right and
drifts; the first five frames show the empty dish. Hand-checked frames (PNG crops of frames 5, 60, 140,
150-190, 230-384): the head, with its two dark eyes, always points right (+x), never more than about
20 degrees off the image's x axis.

Targets (issue 3): followed in at least 95 % of frames, no jump larger than a body length between
consecutive found frames, the head at the right end.

``flowtank_sunfish_station_holding_500x263_mjpg.avi`` (the trackter R package's example, GPL (>= 2);
shared data only): a pumpkinseed sunfish holding station in a flow tank, filmed through a lit floor,
120 frames of 500 x 263 px; the head is at the left; the container says 10 frames/s (shot at about
100). It barely moves, so a median of its own frames holds the fish. Targets (issue 8): the nose at the
snout in at least 95 % of frames, the body length within 10 % of the whole fish in every found frame, no
truncated silhouette reported as fine, and the container's frame rate reported as implausible.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from paper import shared_file
from thunnus.video.source import open_source
from thunnus.video.tracking import ProblemKind, track_source

VIDEO = "larval_zebrafish_free_swim_210x80_ffv1.avi"
SUNFISH = "flowtank_sunfish_station_holding_500x263_mjpg.avi"
SUNFISH_LENGTH_PX = 435.0  # the whole fish, snout to the tail fin's tip, as the clip's notes give it


def footage(name: str) -> Path:
    """A clip of the shared reference videos (skipped when absent, a failure under CI=true)."""
    return shared_file("reference", "videos", name)


@pytest.fixture(scope="module")
def track():
    return track_source(open_source(footage(VIDEO), fps=100.0))


def test_followed_in_most_frames(track) -> None:
    assert track.found_fraction >= 0.95
    assert not track.found[:5].any()  # the empty dish before the fish appears: gaps, not inventions
    assert track.found[5:].all()


def test_no_jump_larger_than_a_body_length(track) -> None:
    found = np.flatnonzero(track.found)
    steps = np.hypot(*np.diff(track.mid[found], axis=0).T)
    assert np.max(steps) < track.body_length_px
    assert np.max(np.hypot(*np.diff(track.nose[found], axis=0).T)) < track.body_length_px


def test_head_at_the_right_end(track) -> None:
    heading = track.columns()["heading_rad"][track.found]
    assert np.all(np.cos(heading) > np.cos(np.radians(30)))  # pointing right, within 30 degrees
    # the nose is the wide end with the eyes: ahead of the mid-body, the tail behind it
    assert np.all(track.nose[track.found, 0] > track.mid[track.found, 0])
    assert np.all(track.tail[track.found, 0] < track.mid[track.found, 0])
    assert np.median(track.orientation_confidence[track.found]) > 0.9


def test_hand_checked_nose_positions(track) -> None:
    """Nose (midway between the front edges of the eyes) read off 16x enlarged frames, to about 1 px."""
    hand = {60: (98.0, 44.5), 200: (138.5, 49.5), 384: (186.0, 53.5)}
    for frame, (x, y) in hand.items():
        assert np.hypot(track.nose[frame, 0] - x, track.nose[frame, 1] - y) < 3.0, (frame, track.nose[frame])


# ------------------------------------------------------------------------------------------------
# a sunfish holding station in a flow tank, filmed through a lit floor: it barely moves
# ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sunfish():
    return track_source(open_source(footage(SUNFISH)))


def test_sunfish_segmented_against_the_field(sunfish) -> None:
    seg = sunfish.info["segmentation"]
    assert seg["model"] == "threshold" and seg["chosen_by"] == "auto", seg
    assert "threshold against the bright field" in sunfish.summary_line()
    assert sunfish.found.all()


def test_sunfish_nose_at_the_snout(sunfish) -> None:
    f = sunfish.found
    left = sunfish.nose[f, 0] < sunfish.tail[f, 0]  # the head is at the left of the picture
    assert left.mean() >= 0.95
    assert np.all(sunfish.nose[f, 0] < 60.0)  # at the snout, not somewhere along the body
    assert np.median(sunfish.orientation_confidence[f]) > 0.9
    assert np.all(sunfish.width_evidence[f] > 0)  # the wide end is the nose end in every frame
    assert np.median(sunfish.motion_evidence[f]) > 0  # and the tail tip is the end that swings


def test_sunfish_whole_body_in_every_found_frame(sunfish) -> None:
    lengths = sunfish.length_px[sunfish.found]
    assert np.all(np.abs(lengths - SUNFISH_LENGTH_PX) < 0.1 * SUNFISH_LENGTH_PX), (lengths.min(), lengths.max())
    steps = np.hypot(*np.diff(sunfish.mid[sunfish.found], axis=0).T)
    assert np.max(steps) < 0.05 * np.median(lengths)  # a fish holding station: no jumps


def test_sunfish_no_truncated_frame_reported_fine(sunfish) -> None:
    flagged = {p.frame for p in sunfish.problems if p.kind is ProblemKind.TRUNCATED}
    assert set(np.flatnonzero(sunfish.truncated)) <= flagged
    assert all(sunfish.orientation_confidence[i] < 0.5 for i in np.flatnonzero(sunfish.truncated))


def test_sunfish_container_frame_rate_reported_implausible(sunfish) -> None:
    check = sunfish.info["frame_rate_check"]
    assert check["fps"] == 10.0 and check["fps_source"] == "container"
    assert not check["plausible_for_the_motion"]
    assert any("frame rate is likely wrong" in w for w in sunfish.warnings)
