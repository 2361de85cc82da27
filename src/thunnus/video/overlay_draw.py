"""Drawing the overlay's marks on one frame: trail, landmarks, animal numbers, label and key.

:func:`draw_frame` draws one track's trail of mid-body diamonds and the frame's nose (red), mid-body
(green) and tail tip (blue) joined by the body line; :func:`draw_label` writes the frame's label (frame,
time, and for problem frames what is wrong) and :func:`key_bar` draws the key to the marks as a bar to
put under a frame. :mod:`thunnus.video.overlay` writes the overlay video and pictures with them.

Colours are BGR (OpenCV). Points are drawn with sub-pixel precision (``shift`` bits).
"""

from __future__ import annotations

import cv2
import numpy as np

from thunnus.video.tracking import ProblemKind, Track

__all__ = [
    "FONT",
    "draw_diamond",
    "draw_frame",
    "draw_label",
    "key_bar",
    "label_text",
    "problem_kinds",
    "to_bgr",
    "trail_indices",
]

_SHIFT = 4
_NOSE = (40, 40, 230)
_MID = (60, 200, 60)
_TAIL = (230, 120, 30)
_WHITE = (255, 255, 255)
_BLACK = (0, 0, 0)
_WARN = (0, 200, 255)
FONT = cv2.FONT_HERSHEY_SIMPLEX


def _pt(p: np.ndarray, scale: float) -> tuple[int, int]:
    return int(round(float(p[0]) * scale * (1 << _SHIFT))), int(round(float(p[1]) * scale * (1 << _SHIFT)))


def draw_diamond(
    image: np.ndarray, c: np.ndarray, r: float, colour: object = _WHITE, outline: object = _BLACK
) -> None:
    """Draw a filled diamond (a trail mark) of half-diagonal ``r`` [px] centred on ``c`` [px] (in place).

    ``colour`` fills it and ``outline`` edges it (BGR, or a grey level on a one-channel image).
    """
    poly = np.array([c + [0, -r], c + [r, 0], c + [0, r], c + [-r, 0]])
    pts = np.round(poly * (1 << _SHIFT)).astype(np.int32)
    cv2.fillPoly(image, [pts], colour, lineType=cv2.LINE_AA, shift=_SHIFT)
    cv2.polylines(image, [pts], True, outline, 1, lineType=cv2.LINE_AA, shift=_SHIFT)


def trail_indices(track: Track, every_s: float) -> np.ndarray:
    """Found frames spaced about ``every_s`` seconds apart (the trail's diamonds)."""
    found = np.flatnonzero(track.found)
    if found.size == 0:
        return found
    fps = float(track.info.get("source", {}).get("fps", 30.0))
    step = max(1, int(round(every_s * fps)))
    return found[(found - found[0]) % step == 0]


def draw_frame(
    image: np.ndarray,
    track: Track,
    index: int,
    trail: np.ndarray,
    scale: float = 1.0,
    number: int | None = None,
    offset: tuple[float, float] = (0.0, 0.0),
) -> np.ndarray:
    """Draw the trail (up to ``index``) and frame ``index``'s landmarks on a BGR image (in place).

    Parameters
    ----------
    image : ndarray, (H, W, 3) uint8
        The frame, or a crop of it, drawn at ``scale`` times the video's pixels.
    track : Track
        The track (pixel landmarks).
    index : int
        Frame index.
    trail : ndarray of int
        Frame indices of the trail's diamonds.
    scale : float
        Size of ``image`` relative to the video's frames.
    number : int or None
        The animal's number, written beside its nose (several animals).
    offset : (float, float)
        Pixel of the video frame at the image's top-left corner (for crops) [px].

    Returns
    -------
    ndarray
        ``image``.
    """
    r = max(2.0, 3.0 * max(scale, 0.5))
    shift = np.asarray(offset, dtype=float)
    for j in trail[trail <= index]:
        draw_diamond(image, (track.mid[j] - shift) * scale, r)
    if track.found[index]:
        nose, mid, tail = (track.nose[index] - shift, track.mid[index] - shift, track.tail[index] - shift)
        pts = np.array([_pt(nose, scale), _pt(mid, scale), _pt(tail, scale)], dtype=np.int32)
        cv2.polylines(image, [pts], False, _WHITE, 1, lineType=cv2.LINE_AA, shift=_SHIFT)
        for p, colour in ((tail, _TAIL), (mid, _MID), (nose, _NOSE)):
            cv2.circle(
                image, _pt(p, scale), int(round(r * (1 << _SHIFT))), colour, -1, lineType=cv2.LINE_AA, shift=_SHIFT
            )
        if number is not None:
            x, y = int(round(nose[0] * scale + 2 * r)), int(round(nose[1] * scale - 2 * r))
            cv2.putText(image, str(number), (x, y), FONT, 0.45, _BLACK, 3, cv2.LINE_AA)
            cv2.putText(image, str(number), (x, y), FONT, 0.45, _WHITE, 1, cv2.LINE_AA)
    return image


def problem_kinds(tracks: list[Track]) -> list[dict[int, set[ProblemKind]]]:
    """Per track, the problem kinds of each problem frame."""
    out: list[dict[int, set[ProblemKind]]] = []
    for track in tracks:
        table: dict[int, set[ProblemKind]] = {}
        for p in track.problems:
            table.setdefault(p.frame, set()).add(p.kind)
        out.append(table)
    return out


def label_text(
    tracks: list[Track], index: int, kinds: list[dict[int, set[ProblemKind]]]
) -> tuple[str, tuple[int, int, int]]:
    """The label of frame ``index`` (frame, time [s], and per animal a gap, a cut body or a doubtful
    orientation) and its colour (BGR: white, or amber when something is wrong); ``kinds`` as
    :func:`problem_kinds` gives them."""
    t = float(tracks[0].t[index])
    text = f"frame {index}  t {t:.2f} s"
    colour = _WHITE
    flags = []
    for k, track in enumerate(tracks):
        tag = f"#{k + 1} " if len(tracks) > 1 else ""
        if not track.found[index]:
            flags.append(tag + "GAP")
        elif ProblemKind.TRUNCATED in kinds[k].get(index, ()):
            flags.append(tag + "cut")
        elif track.orientation_confidence[index] < 0.5:
            flags.append(tag + f"orientation? {track.orientation_confidence[index]:.2f}")
    if flags:
        text += "  " + ", ".join(flags)
        colour = _WARN
    return text, colour


def draw_label(
    image: np.ndarray, tracks: list[Track], index: int, kinds: list[dict[int, set[ProblemKind]]], size: float = 0.5
) -> None:
    """Write :func:`label_text` in a black box at the image's top-left corner (in place), at font scale
    ``size``; on a narrow image smaller (down to 0.3) and then on two lines."""
    text, colour = label_text(tracks, index, kinds)
    (tw, th), base = cv2.getTextSize(text, FONT, size, 1)
    room = image.shape[1] - 10
    if tw > room:  # a narrow frame: a smaller font, down to 0.3, then two lines
        size = max(0.3, size * room / tw)
        (tw, th), base = cv2.getTextSize(text, FONT, size, 1)
        if tw > room and "  " in text:
            first, rest = text.split("  ", 1)
            _label_lines(image, [first, rest.strip()], colour, size)
            return
    cv2.rectangle(image, (0, 0), (tw + 10, th + base + 8), _BLACK, -1)
    cv2.putText(image, text, (5, th + 4), FONT, size, colour, 1, cv2.LINE_AA)


def _label_lines(image: np.ndarray, lines: list[str], colour: tuple[int, int, int], size: float) -> None:
    (_, th), base = cv2.getTextSize("Ag", FONT, size, 1)
    row = th + base + 3
    width = max(cv2.getTextSize(line, FONT, size, 1)[0][0] for line in lines) + 10
    cv2.rectangle(image, (0, 0), (min(width, image.shape[1] - 1), row * len(lines) + 4), _BLACK, -1)
    for k, line in enumerate(lines):
        cv2.putText(image, line, (5, th + 3 + k * row), FONT, size, colour, 1, cv2.LINE_AA)


def key_bar(width: int, size: float = 0.35) -> np.ndarray:
    """The key to the marks as a bar to put under a frame: nose, mid-body, tail tip, the trail's
    diamonds (BGR, white on black; the items wrap onto more rows when the frame is narrow)."""
    items = [("nose", _NOSE), ("mid-body", _MID), ("tail tip", _TAIL), ("mid-body, every 0.5 s", None)]
    (_, th), base = cv2.getTextSize("Ag", FONT, size, 1)
    row_h = th + base + 5
    widths = [cv2.getTextSize(name, FONT, size, 1)[0][0] + 22 for name, _ in items]
    rows: list[list[int]] = [[]]
    used = 4
    for k, item_w in enumerate(widths):
        if rows[-1] and used + item_w > width:
            rows.append([])
            used = 4
        rows[-1].append(k)
        used += item_w
    bar = np.zeros((row_h * len(rows) + 2, width, 3), np.uint8)
    for r, members in enumerate(rows):
        x = 4
        cy = 1 + r * row_h + row_h // 2
        for k in members:
            name, colour = items[k]
            if colour is None:
                draw_diamond(bar, np.array([x + 6.0, float(cy)]), 4.0)
            else:
                cv2.circle(bar, (x + 6, cy), 4, colour, -1, cv2.LINE_AA)
            cv2.putText(bar, name, (x + 13, cy + th // 2), FONT, size, _WHITE, 1, cv2.LINE_AA)
            x += widths[k]
    return bar


def to_bgr(frame: np.ndarray) -> np.ndarray:
    """A decoded frame as 8-bit BGR (16-bit frames keep their high byte; grey frames become colour)."""
    image = frame if frame.dtype == np.uint8 else (frame >> 8).astype(np.uint8)
    if image.ndim == 2:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    return np.ascontiguousarray(image)
