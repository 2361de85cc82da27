"""Acceptance on real footage nobody here made: a larval zebrafish filmed from above.

``../shared/reference/videos/larval_zebrafish_free_swim_210x80_ffv1.avi`` (the stytra project's
example, GPL-3.0-or-later; it stays in shared data and is never copied into this repository): 385
frames of 210 x 80 px, lossless FFV1, about 100 frames/s. The fish rests, swims a bout to the right and
drifts; the first five frames show the empty dish. Hand-checked frames (PNG crops of frames 5, 60, 140,
150-190, 230-384): the head, with its two dark eyes, always points right (+x), never more than about
20 degrees off the image's x axis.

Targets (issue 3): followed in at least 95 % of frames, no jump larger than a body length between
consecutive found frames, the head at the right end.
"""

from __future__ import annotations

import numpy as np
import pytest

from paper import shared_file
from thunnus.video.source import open_source
from thunnus.video.track import track_source

VIDEO = "larval_zebrafish_free_swim_210x80_ffv1.avi"


@pytest.fixture(scope="module")
def track():
    path = shared_file("reference", "videos", VIDEO)
    return track_source(open_source(path, fps=100.0))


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
    heading = track.columns()["heading"][track.found]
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
