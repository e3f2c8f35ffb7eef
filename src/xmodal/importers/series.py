"""Time series from a log, their checks, resampling onto one uniform grid, and camera-frame selection."""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from xmodal.core.channels import TIME_COLUMN
from xmodal.core.errors import InputError
from xmodal.importers.mapping import Rig

log = logging.getLogger("xmodal.importers")
UPSAMPLED_SHARE = 0.9  # a source slower than 90 % of the output rate is interpolated up: said in the log


@dataclass(frozen=True)
class Series:
    """Samples of some channels on one clock; `where` (a file) and `what` (topic, column) name it in errors."""

    where: Path
    what: str
    times: np.ndarray  # seconds, strictly increasing, on the recording's clock
    values: np.ndarray  # (n, len(channels))
    channels: tuple[str, ...]
    # per channel: the centre a recording's median angle is brought near (quaternion angles), else None
    turn_centres: tuple[float | None, ...] | None = None
    # per sample, its time on the clock that spans and trials count on: a bag's receive clock, in seconds
    # from the bag's start, whatever stamps `times` holds; None for a CSV log (its one clock is `times`)
    span_times: np.ndarray | None = None

    @property
    def span_clock(self) -> np.ndarray:
        """Times on the clock of `span_s` and of trial cuts: one clock for every source of a log, so a
        span read off `xmodal inspect` selects the same stretch whatever stamps a source is read by."""
        return self.times if self.span_times is None else self.span_times

    @property
    def span_clock_name(self) -> str:
        """Which clock `span_clock` is, for messages that give a position on it."""
        if self.span_times is None:
            return "from the log's first row (the clock span_s counts on)"
        return "on the bag's receive clock (from its first message, as span_s and xmodal inspect count)"


def recentre(series: Series) -> Series:
    """Shift each angle channel of a recording by whole turns so that its median lies within ±180°
    of its centre (Feed.turn_centres): applied to each recording once cut from its log, so the
    turns the log made before the recording do not carry into it."""
    if series.turn_centres is None or all(c is None for c in series.turn_centres):
        return series
    values = series.values.copy()
    for j, centre in enumerate(series.turn_centres):
        if centre is not None:
            values[:, j] -= 360.0 * np.round((np.median(values[:, j]) - centre) / 360.0)
    return replace(series, values=values)


def within(series: Series, span_s: tuple[float, float] | None) -> Series:
    """The samples inside a trial's span (seconds on the span clock, from the log's start), from its
    start up to, not including, its end; None: all."""
    if span_s is None:
        return series
    clock = series.span_clock
    keep = (clock >= span_s[0]) & (clock < span_s[1])
    if keep.sum() < 2:
        raise InputError(
            series.where,
            f"{series.what}: the span {[round(t, 3) for t in span_s]} s holds {int(keep.sum())} sample(s); "
            f"the source runs {clock[0]:.3f}-{clock[-1]:.3f} s from the log's start",
        )
    cut = None if series.span_times is None else series.span_times[keep]
    return replace(series, times=series.times[keep], values=series.values[keep], span_times=cut)


def trial_spans(series: list[Series], pause_s: float) -> list[tuple[float, float]]:
    """A log's trials: the stretches between its pauses, a pause being a silence longer than pause_s
    in any source (a recorder paused between trials). A stretch where some source has fewer than two
    samples is no trial (a lone message before a pause, a source that starts later). Seconds from the
    log's start on the span clock (Series.span_clock), in time order; the times must be checked
    (`check_times`)."""
    clocks = [s.span_clock for s in series]
    pauses = sorted((float(t[i]), float(t[i + 1])) for t in clocks for i in np.flatnonzero(np.diff(t) > pause_s))
    # overlapping pauses of several sources are one pause of the log (a group of pauses): the stretch
    # before it ends with the last source to stop and the next starts with the first to restart, so
    # that sources stopping or restarting a few microseconds apart keep their edge samples
    groups: list[list[tuple[float, float]]] = []
    for pause in pauses:
        if groups and pause[0] < max(end for _, end in groups[-1]):
            groups[-1].append(pause)
        else:
            groups.append([pause])
    begin, stretches = min(float(t[0]) for t in clocks), []
    for group in groups:
        starts, ends = [a for a, _ in group], [b for _, b in group]
        stop, restart = max(starts), min(ends)
        if stop >= restart:  # the pauses only chain, with no silence common to all: cut around all of them
            stop, restart = min(starts), max(ends)
        if stop >= begin:
            stretches.append((begin, stop))
        begin = max(begin, restart)
    stretches.append((begin, max(float(t[-1]) for t in clocks)))
    return [(a, b) for a, b in stretches if all(((t >= a) & (t <= b)).sum() >= 2 for t in clocks)]


def cut_log(
    series: list[Series], span_s: tuple[float, float] | None, trial: int | None, rig: Rig, where: Path
) -> list[Series]:
    """A recording's part of a log (a span, the trial-th stretch between pauses, or all of it), checked."""
    if trial is not None:
        for s in series:  # a glitch in the stamps must fail, not pass for a pause
            check_times(s)
        spans = trial_spans(series, rig.pause_s)
        listed = ", ".join(f"{k}: [{a:.3f}, {b:.3f}] s" for k, (a, b) in enumerate(spans))
        if trial >= len(spans):
            raise InputError(
                where,
                f"trial {trial}: the log holds {len(spans)} trial(s) between pauses longer than "
                f"pause_s ({rig.pause_s} s): {listed}",
            )
        start, end = spans[trial]
        log.info("%s: trial %d, [%.3f, %.3f] s (the log's trials: %s)", where, trial, start, end, listed)
        span_s = (start, float(np.nextafter(end, np.inf)))  # a trial ends with its last sample
    elif span_s is not None:
        last = max(float(s.span_clock[-1]) for s in series)
        if span_s[1] > last:
            log.warning("%s: span_s %s ends after the log, which ends at %.3f s", where, list(span_s), last)
    cut = [recentre(within(s, span_s)) for s in series]
    for s in cut:
        check_series(s, rig.max_gap_s)
    return cut


def check_times(series: Series) -> None:
    """At least two samples, at finite and strictly increasing times."""
    t, where, what = series.times, series.where, series.what
    if len(t) < 2:
        raise InputError(where, f"{what}: {len(t)} sample(s); need at least 2")
    if not np.isfinite(t).all():
        raise InputError(where, f"{what}: NaN/inf timestamp at sample {int(np.argmin(np.isfinite(t)))}")
    dt = np.diff(t)
    if (dt <= 0).any():
        i = int(np.argmax(dt <= 0)) + 1
        raise InputError(
            where,
            f"{what}: timestamps out of order: sample {i} at {t[i]:.6f} "
            f"s is not after sample {i - 1} at {t[i - 1]:.6f} s",
        )


def printed_above(value: float, limit: float) -> str:
    """`value` (> limit) with the fewest decimals, at least 3, at which it prints above `limit`: a gap of
    0.10000014 s must not read as the 0.1 s it exceeds."""
    for decimals in range(3, 16):
        text = f"{value:.{decimals}f}"
        if float(text) > limit:
            return text
    return repr(value)


def check_series(series: Series, max_gap_s: float) -> None:
    """`check_times`, no silence longer than max_gap_s, finite values."""
    check_times(series)
    t, where, what = series.times, series.where, series.what
    dt = np.diff(t)
    if dt.max() > max_gap_s:
        i = int(np.argmax(dt))
        # the position on the span clock, where a user finds it with xmodal inspect and cuts it with span_s;
        # the stamps (a header clock a year off) would say nothing there
        raise InputError(
            where,
            f"{what}: gap of {printed_above(float(dt[i]), max_gap_s)} s in its timestamps after "
            f"{series.span_clock[i]:.3f} s {series.span_clock_name}, longer than max_gap_s ({max_gap_s} s)",
        )
    bad = ~np.isfinite(series.values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise InputError(where, f"{what}: NaN/inf value for channel '{series.channels[col]}' at sample {row}")


def resample(series: list[Series], rig: Rig, where: Path) -> tuple[float, float, pd.DataFrame]:
    """Interpolate every channel onto one grid at the rig's rate over the span all sources cover.

    Returns the span (start, end) on the sources' clock and the signals with time_s from the start.
    """
    start, end = max(s.times[0] for s in series), min(s.times[-1] for s in series)
    n = int(np.floor((end - start) * rig.rate_hz + 1e-9)) + 1 if end > start else 0
    if n < 2:
        spans = ", ".join(f"{s.what} {s.times[0]:.3f}-{s.times[-1]:.3f} s" for s in series)
        raise InputError(where, f"the signal sources do not overlap in time ({spans})")
    grid = start + np.arange(n) / rig.rate_hz
    columns = {TIME_COLUMN: grid - start}
    for s in series:  # slow sources and constant channels: ImportNotes, once for the whole import
        for j, channel in enumerate(s.channels):
            columns[channel] = np.interp(grid, s.times, s.values[:, j])
    return start, end, pd.DataFrame({c: columns[c] for c in [TIME_COLUMN, *rig.channel_names]})


def select_frames(
    frames: Iterable[tuple[float, Callable[[], np.ndarray]]],
    span: tuple[float, float],
    rig: Rig,
    where: Path,
    what: str,
) -> Iterator[tuple[float, np.ndarray]]:
    """Yield (time_s from span start, RGB) for the frames inside the span, about frame_rate_hz apart.

    `frames` yields (time, loader) so that skipped frames are never decoded. A kept frame follows
    the previous one by at least 3/4 of a frame period: a faster camera is thinned, jitter is kept.
    """
    start, end = span
    period = 1.0 / rig.frame_rate_hz
    min_step = 0.75 * period
    previous, last_kept, kept, first = -np.inf, -np.inf, 0, None
    for t, load in frames:
        if not np.isfinite(t):
            raise InputError(where, f"{what}: a frame has no valid timestamp ({t})")
        if t <= previous:
            raise InputError(where, f"{what}: frame timestamps out of order ({t:.6f} s after {previous:.6f} s)")
        previous, first = t, t if first is None else first
        if t < start or t > end or t - last_kept < min_step:
            continue
        rgb = load()
        want = (int(rig.camera["height_px"]), int(rig.camera["width_px"]), 3)
        if rgb.shape != want:
            raise InputError(
                where,
                f"{what}: frame at {t:.3f} s is {rgb.shape[1]}x{rgb.shape[0]} px, the camera block says "
                f"{want[1]}x{want[0]} (rectify or crop the frames to the camera described)",
            )
        # the labels come from these frames: every part of the signals needs one within a few periods
        reach = start if kept == 0 else last_kept
        if t - reach > 3 * period:
            raise InputError(
                where,
                f"{what}: no camera frame between {reach - start:.3f} and {t - start:.3f} s of the signals "
                f"(more than 3 frame periods), so windows there would have no label",
            )
        last_kept, kept = t, kept + 1
        yield t - start, rgb
    if kept == 0:
        found = "no frames" if first is None else f"frames at {first:.3f}-{previous:.3f} s"
        hint = ""
        if first is not None and min(abs(first - end), abs(previous - start)) > 60:  # minutes apart: two clocks
            hint = (
                f"; the camera and the signals are {abs(first - start):.0f} s apart, so their stamps come from "
                "different clocks: set 'stamp: receive' on the image topic (or on the signal topics)"
            )
        raise InputError(
            where, f"{what}: no camera frame inside the span of the signals ({start:.3f}-{end:.3f} s; {found}){hint}"
        )
    if end - last_kept > 3 * period:
        raise InputError(
            where,
            f"{what}: the camera stops at {last_kept - start:.3f} s, the signals at {end - start:.3f} s; "
            f"windows at the end would have no label",
        )


# --- what the import warns about once, over all its recordings ---------------------------------

NAMED = 3  # recordings a warning names before it only counts the rest


def named(recordings: list[str]) -> str:
    """A few recording names, the rest counted."""
    more = len(recordings) - NAMED
    return ", ".join(recordings[:NAMED]) + (f", and {more} more" if more > 0 else "")


@dataclass(frozen=True)
class QuaternionFeed:
    """The yaw, pitch and roll channels of one quaternion feed and its centre_deg."""

    channels: tuple[str, ...]
    centres: tuple[float, ...]


def quaternion_feeds(series: Series) -> dict[str, tuple[QuaternionFeed, int]]:
    """channel -> (the quaternion feed it comes from, its position there: 0 yaw, 1 pitch, 2 roll). A
    quaternion feed gives three consecutive channels, each with a centre (Feed.turn_centres), every
    other feed None: the runs of centres split into feeds by threes."""
    centres = series.turn_centres or (None,) * len(series.channels)
    feeds, j = {}, 0
    while j < len(centres):
        if centres[j] is None:
            j += 1
            continue
        feed = QuaternionFeed(tuple(series.channels[j : j + 3]), tuple(centres[j : j + 3]))
        feeds.update({channel: (feed, position) for position, channel in enumerate(feed.channels)})
        j += 3
    return feeds


def angle_channels(series: list[Series], rig: Rig) -> dict[str, tuple[QuaternionFeed | None, int]]:
    """The angle channels: those a quaternion feeds (with the feed and their position in it), and every
    other pose channel in degrees (fed as a plain number, which the import does not recentre)."""
    angles = {}
    for s in series:
        angles.update(quaternion_feeds(s))
    for channel in rig.channels:
        if channel["name"] not in angles and channel["group"] == "pose" and channel["unit"] == "deg":
            angles[channel["name"]] = (None, 0)
    return angles


@dataclass
class AngleSpread:
    """Where one angle channel's values lie over all recordings: enough to tell a pose that the
    recordings give on both sides of ±180°, a turn apart, which the scalers would read as two."""

    feed: QuaternionFeed | None  # None: fed as a plain number
    position: int = 0  # in its feed: 0 yaw, 1 pitch, 2 roll
    occupied: np.ndarray = field(default_factory=lambda: np.zeros(360, dtype=bool))  # 1° bins of the circle
    lowest: float = np.inf
    highest: float = -np.inf
    medians: list[tuple[str, float]] = field(default_factory=list)  # (recording, median)

    def add(self, recording: str, values: np.ndarray) -> None:
        self.occupied[np.floor(np.mod(values, 360.0)).astype(int) % 360] = True
        self.lowest, self.highest = min(self.lowest, values.min()), max(self.highest, values.max())
        self.medians.append((recording, float(np.median(values))))

    def arc(self) -> tuple[float, float]:
        """(start, length) in degrees of the shortest arc of the circle that holds every value: the
        circle less its longest empty stretch, which may run across 0°."""
        empty = np.concatenate([~self.occupied, ~self.occupied])  # twice round: a stretch may cross 0°
        longest, end, run = 0, 0, 0
        for k, is_empty in enumerate(empty):
            run = run + 1 if is_empty else 0
            if run > longest:
                longest, end = run, k
        if longest == 0:
            return 0.0, 360.0
        return float((end + 1) % 360), 360.0 - min(longest, 359)

    def joining_centre(self) -> float | None:
        """The centre_deg for this angle that makes its values contiguous where, as imported, they lie a
        turn apart: they span half a turn or more, yet on the circle they fit in less than half a turn.
        None where they are contiguous. 180 where it serves (the docs' value, ±180° being where the split
        falls), else the arc's middle to 10°."""
        start, length = self.arc()
        if self.highest - self.lowest < 180.0 or length >= 180.0:
            return None
        middle = (start + length / 2.0) % 360.0
        if abs(middle - 180.0) < 180.0 - length / 2.0:  # the whole arc within half a turn of 180
            return 180.0
        return float((round(middle / 10.0) * 10 + 180) % 360 - 180)

    def clusters(self) -> str:
        """The recordings by the turn their median lies on, the higher turn first: `at 168.6 to 176.1 in 2
        recordings (...) and at -176.4 to -169.0 in 2 (...)`."""
        start, _ = self.arc()
        turns: dict[int, list[tuple[str, float]]] = {}
        for recording, median in self.medians:
            turns.setdefault(int(np.floor((median - start) / 360.0)), []).append((recording, median))
        parts = []
        for turn in sorted(turns, reverse=True):
            medians = [m for _, m in turns[turn]]
            lowest, highest = f"{min(medians):.1f}", f"{max(medians):.1f}"
            at = lowest if lowest == highest else f"{lowest} to {highest}"
            parts.append(f"at {at}° in {len(medians)} ({named([r for r, _ in turns[turn]])})")
        return " and ".join(parts)

    def cut(self) -> str:
        """Where the recentring splits this angle: half a turn from its centre (±180° for a plain number)."""
        centre = 0.0 if self.feed is None else self.feed.centres[self.position]
        cut = (centre + 180.0 + 180.0) % 360.0 - 180.0  # in [-180, 180)
        return "±180°" if cut == -180.0 else f"{cut:g}° (half a turn from its centre_deg)"


@dataclass
class ImportNotes:
    """What the import warns about over all its recordings, said once per channel at its end rather
    than once per channel and recording (a still robot gave 18 lines for one fact)."""

    recordings: list[str] = field(default_factory=list)
    constant: dict[str, list[tuple[str, float]]] = field(default_factory=dict)  # channel -> (recording, value)
    angles: dict[str, AngleSpread] = field(default_factory=dict)
    slow: dict[str, list[tuple[str, float]]] = field(default_factory=dict)  # source -> (recording, its rate)
    rate_hz: float = 0.0  # the rig's, which slow sources are interpolated up to

    def observe(self, recording: str, series: list[Series], signals: pd.DataFrame, rig: Rig) -> None:
        """Note one recording's signals as written (on the grid: what the scalers will see)."""
        self.recordings.append(recording)
        self.rate_hz = rig.rate_hz
        for s in series:
            rate = 1.0 / float(np.median(np.diff(s.times)))
            if rate < UPSAMPLED_SHARE * rig.rate_hz:
                self.slow.setdefault(s.what, []).append((recording, rate))
        for channel in rig.channel_names:
            column = signals[channel].to_numpy()
            if np.ptp(column) == 0:
                self.constant.setdefault(channel, []).append((recording, float(column[0])))
        for channel, (feed, position) in angle_channels(series, rig).items():
            self.angles.setdefault(channel, AngleSpread(feed, position)).add(recording, signals[channel].to_numpy())

    def slow_lines(self) -> list[str]:
        lines = []
        for what, found in self.slow.items():
            low, high = f"{min(r for _, r in found):.1f}", f"{max(r for _, r in found):.1f}"
            rate = low if low == high else f"{low} to {high}"
            lines.append(
                f"{what} runs at {rate} Hz and is interpolated up to {self.rate_hz:g} Hz in {len(found)} of "
                f"{len(self.recordings)} recordings ({named([recording for recording, _ in found])})"
            )
        return lines

    def constant_lines(self) -> list[str]:
        lines = []
        for channel, found in self.constant.items():
            values = sorted({value for _, value in found})
            at = (
                f"({values[0]:g})" if len(values) == 1 else f"at {len(values)} values, {values[0]:g} to {values[-1]:g},"
            )
            lines.append(
                f"channel {channel} is constant {at} over {len(found)} of {len(self.recordings)} recordings "
                f"({named([recording for recording, _ in found])})"
            )
        return lines

    def angle_lines(self) -> list[str]:
        joining = {channel: spread.joining_centre() for channel, spread in self.angles.items()}
        return [
            f"channel {channel} lies on both sides of {spread.cut()} over the recordings, a turn apart: its "
            f"recordings' medians lie {spread.clusters()}, so the scalers would read one pose as two; "
            + fix(channel, spread, joining)
            for channel, spread in self.angles.items()
            if joining[channel] is not None
        ]


def fix(channel: str, spread: AngleSpread, joining: dict[str, float | None]) -> str:
    """What to write into the mapping so that one pose gets one number in every recording: the feed's
    centre_deg with the joining centre of each of its angles that needs one, so that any one line
    gives the whole fix."""
    if spread.feed is None:
        return (
            "it is fed as a plain number, which the import neither unwraps nor recentres: feed the orientation "
            f"as a quaternion, with {joining[channel]:g} for this angle in its centre_deg (docs/import.md)"
        )
    feed = spread.feed
    centres = [c if joining.get(name) is None else joining[name] for name, c in zip(feed.channels, feed.centres)]
    listed = ", ".join(f"{c:g}" for c in centres)
    return (
        f"add centre_deg: [{listed}] to the quaternion feed of {', '.join(feed.channels)} "
        "(yaw, pitch, roll; docs/import.md)"
    )
