"""Mamdani aggregation and defuzzification: exact for piecewise-linear sets, else on a grid.

The aggregated output set of a Mamdani system with min implication and max
aggregation is ``mu(y) = max_k min(W_k, mu_k(y))``, where ``W_k`` is the largest
(weighted) firing strength of the rules that conclude set ``k``. Both aggregators below
represent ``mu`` on ``[lo, hi]`` as a piecewise-linear function over segments and
defuzzify it with the closed forms for linear pieces:

- :class:`ExactAggregate` (sets with vertices: ``trimf``, ``trapmf``; min/max only).
  ``mu`` is piecewise linear with kinks only at the sets' vertices, at the static
  crossings of two sets' sloped pieces, and where a sloped piece of any set meets a
  clipping level ``W_j``. It evaluates ``mu`` at the two Gauss-Legendre points of every
  segment between consecutive candidates, which is exact for linear pieces (and
  for their first moment) and never looks at ``mu`` on a kink or a shoulder's jump.
  The centroid is exact to rounding: no universe resolution at all. For one sample,
  :meth:`ExactAggregate.centroid` gives the same centroid in plain Python (NumPy's
  per-call cost is larger than the arithmetic), from tables built at construction.
- :class:`GridAggregate` (any sets and any implication/aggregation). ``mu`` is sampled
  at ``n`` evenly spaced points (the toolbox samples 101) and linearly interpolated
  between them, as scikit-fuzzy's ``defuzz`` does; its centroid error is
  ``O(h^2)`` for a spacing ``h`` where ``mu`` is smooth and ``O(h)`` near jumps.

When ``mu`` is identically zero (no rule fired), every method returns ``fallback``, the
middle of the output range, as the toolbox does, never NaN.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Callable, Sequence
from operator import itemgetter
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = ["DEFUZZ_METHODS", "DefuzzMethod", "ExactAggregate", "GridAggregate"]

FloatArray = NDArray[np.float64]
DefuzzMethod = Literal["centroid", "bisector", "mom", "som", "lom"]
DEFUZZ_METHODS: tuple[str, ...] = ("centroid", "bisector", "mom", "som", "lom")

_HALF_GAUSS = 0.5 / np.sqrt(3.0)  # Gauss-Legendre points at mid +- width / (2 sqrt 3)
_PEAK_TOLERANCE = 1e-12  # relative: a segment end within this of the peak is at the peak
_MAX_GROUPS = 64  # ExactAggregate.centroid loops over the groups: beyond, NumPy is as fast

_Line = tuple[int, float, float]  # (set k, mu_k at the left end, at the right end)
_Piece = tuple[float, float, tuple[_Line, ...]]  # (x0, x1, the sets not zero there)
_Segment = tuple[float, float, float, float]  # (x0, x1, h(x0+), h(x1-)), h linear between
_Band = tuple[float, float, float, float, float, float, float, float]  # see _bands


def _by_segments(
    left: FloatArray,
    width: FloatArray,
    mu_left: FloatArray,
    mu_right: FloatArray,
    method: DefuzzMethod,
    fallback: float,
) -> FloatArray:
    """Bisector, mom, som or lom of rows of piecewise-linear sets, segment by segment.

    Row ``b`` is the set that is linear on each segment ``[left, left + width]`` from
    ``mu_left`` to ``mu_right``. Arrays are ``(B, S)`` (``left`` and ``width`` may be
    ``(S,)``, shared by every row). (The centroid, linear in the samples, is computed
    by each aggregator directly.)

    Args:
        left: Left ends of the segments (units of the output).
        width: Segment widths, >= 0.
        mu_left: Membership at each segment's left end (limit from the right).
        mu_right: Membership at each segment's right end (limit from the left).
        method: ``bisector`` (splits the area in halves), ``som``/``lom``
            (smallest/largest point of maximum membership), ``mom`` (mean of the
            maximising set: the length-weighted mean of its intervals, or of its
            smallest and largest point if it has no length).
        fallback: The result for an empty set (zero area, or zero peak).

    Returns:
        ``(B,)`` crisp values.
    """
    left, width = np.broadcast_arrays(left, width, mu_left)[:2]
    if method == "bisector":
        segment_area = 0.5 * width * (mu_left + mu_right)
        area = segment_area.sum(axis=1)
        empty = ~(area > 0.0)
        safe_area = np.where(empty, 1.0, area)
        cumulative = np.cumsum(segment_area, axis=1)
        half = 0.5 * safe_area
        rows = np.arange(len(area))
        k = np.argmax(cumulative >= half[:, None], axis=1)
        rest = half - (cumulative[rows, k] - segment_area[rows, k])
        mu0, w = mu_left[rows, k], width[rows, k]
        slope = np.divide(mu_right[rows, k] - mu0, w, out=np.zeros_like(w), where=w > 0.0)
        # mu0 t + slope t^2 / 2 = rest, in the form that is stable for slope -> 0.
        root = mu0 + np.sqrt(np.maximum(mu0 * mu0 + 2.0 * slope * rest, 0.0))
        t = np.divide(2.0 * rest, root, out=np.zeros_like(root), where=root > 0.0)
        return np.where(empty, fallback, left[rows, k] + np.minimum(t, w))
    peak = np.maximum(mu_left.max(axis=1), mu_right.max(axis=1))
    empty = ~(peak > 0.0)
    level = (peak * (1.0 - _PEAK_TOLERANCE))[:, None]
    at_left, at_right = mu_left >= level, mu_right >= level
    right = left + width
    smallest = np.minimum(
        np.where(at_left, left, np.inf).min(axis=1), np.where(at_right, right, np.inf).min(axis=1)
    )
    largest = np.maximum(
        np.where(at_left, left, -np.inf).max(axis=1), np.where(at_right, right, -np.inf).max(axis=1)
    )
    if method == "som":
        result = smallest
    elif method == "lom":
        result = largest
    else:
        plateau = np.where(at_left & at_right, width, 0.0)
        length = plateau.sum(axis=1)
        mean = (plateau * (left + 0.5 * width)).sum(axis=1) / np.where(length > 0.0, length, 1.0)
        result = np.where(length > 0.0, mean, 0.5 * (smallest + largest))
    return np.where(empty, fallback, result)


class GridAggregate:
    """Output sets sampled on ``n`` evenly spaced points of ``[lo, hi]``.

    Args:
        sets: The output membership functions that rules conclude.
        lo: Lower end of the output range.
        hi: Upper end, > ``lo``.
        n: Number of samples, >= 2 (the spacing is ``(hi - lo) / (n - 1)``).
    """

    def __init__(
        self, sets: Sequence[Callable[[FloatArray], FloatArray]], lo: float, hi: float, n: int
    ):
        self.points = np.linspace(lo, hi, n)
        self.curves = np.array([mf(self.points) for mf in sets], dtype=float).reshape(-1, n)
        self._left = self.points[:-1]
        self._width = np.diff(self.points)
        # Area and first moment of the linear interpolant are linear in the samples.
        self._area = np.zeros(n)
        self._area[:-1] += 0.5 * self._width
        self._area[1:] += 0.5 * self._width
        self._moment = np.zeros(n)
        self._moment[:-1] += 0.5 * self._width * self._left + self._width**2 / 6.0
        self._moment[1:] += 0.5 * self._width * self._left + self._width**2 / 3.0

    @property
    def columns(self) -> int:
        """Work per input row, to size the chunks of a batch."""
        return max(1, self.curves.size)

    def aggregate(
        self, levels: FloatArray, sets: Sequence[int], implication: str, aggregation: str
    ) -> FloatArray:
        """Sample the aggregated set, ``(B, n)``.

        Args:
            levels: ``(B, Q)`` activation of each implied set.
            sets: For each of the ``Q`` columns, the index of its set in ``sets``.
            implication: ``min`` (clip) or ``prod`` (scale).
            aggregation: ``max``, ``sum`` or ``probor`` (``a + b - a b``).
        """
        if aggregation == "max" and tuple(sets) == tuple(range(len(self.curves))):
            column = levels[:, :, None]
            implied = (
                np.minimum(column, self.curves) if implication == "min" else column * self.curves
            )
            return implied.max(axis=1, initial=0.0)
        total = np.zeros((levels.shape[0], self.curves.shape[1]))
        for q, k in enumerate(sets):
            level = levels[:, q : q + 1]
            curve = self.curves[k]
            implied = np.minimum(level, curve) if implication == "min" else level * curve
            if aggregation == "max":
                np.maximum(total, implied, out=total)
            elif aggregation == "sum":
                total += implied
            else:
                total += implied - total * implied
        return total

    def defuzzify(
        self,
        levels: FloatArray,
        sets: Sequence[int],
        implication: str,
        aggregation: str,
        method: DefuzzMethod,
        fallback: float,
    ) -> FloatArray:
        """Crisp outputs ``(B,)``.

        ``levels``, ``sets``, ``implication`` and ``aggregation`` are as in
        :meth:`aggregate`; ``method`` is one of :data:`DEFUZZ_METHODS` (``mom`` averages
        the samples at the maximum, as the toolbox and scikit-fuzzy do); ``fallback`` is
        returned for an empty set.
        """
        mu = self.aggregate(levels, sets, implication, aggregation)
        if method == "centroid":
            return _ratio(mu @ self._moment, mu @ self._area, fallback)
        if method == "mom":  # the toolbox's: the mean of the samples at the maximum
            peak = mu.max(axis=1, keepdims=True)
            at_peak = (mu >= peak * (1.0 - _PEAK_TOLERANCE)) & (peak > 0.0)
            return _ratio(at_peak @ self.points, at_peak.sum(axis=1, dtype=float), fallback)
        return _by_segments(self._left, self._width, mu[:, :-1], mu[:, 1:], method, fallback)


class ExactAggregate:
    """Exact max-min aggregation of piecewise-linear output sets on ``[lo, hi]``.

    :meth:`defuzzify` takes a batch of levels in NumPy; :meth:`centroid` takes one
    sample in plain Python, for the controllers that evaluate once per period.

    Args:
        vertices: For each set that rules conclude, its vertices ``(x, mu)`` (see
            :attr:`interact.fuzzy.membership.MembershipFunction.vertices`).
        lo: Lower end of the output range.
        hi: Upper end, > ``lo``.
    """

    def __init__(self, vertices: Sequence[Sequence[tuple[float, float]]], lo: float, hi: float):
        self._lo, self._hi = lo, hi
        outlines = [_outline(v, lo, hi) for v in vertices]
        # All sets in one np.interp call: set k lives on [lo, hi] shifted by k * span.
        span = 2.0 * (hi - lo)
        self._shifts = span * np.arange(len(outlines), dtype=float)[:, None, None, None]
        self._xp = np.array([x + k * span for k, o in enumerate(outlines) for x, _ in o])
        self._fp = np.array([y for o in outlines for _, y in o])
        supports = [(max(v[0][0], lo), min(v[-1][0], hi)) for v in vertices]
        pieces = [  # (k, a, b): a sloped piece from point a to point b of set k, in range
            (k, a, b)
            for k, o in enumerate(outlines)
            for a, b in zip(o[:-1], o[1:], strict=True)
            if a[0] < b[0] and a[1] != b[1]
        ]
        static = [x for o in outlines for x, _ in o]
        for i, (k, a, b) in enumerate(pieces):  # where two sloped pieces cross (W-free)
            for m, c, d in pieces[i + 1 :]:
                x = _intersection(a, b, c, d)
                if m != k and x is not None:
                    static.append(x)
        self._static = np.unique(np.clip(static, lo, hi))
        # A sloped piece of any set can meet the clipping level W_j of any set j whose
        # support overlaps it: one candidate kink per such (piece, j).
        pairs = [
            (j, a, b)
            for _, a, b in pieces
            for j, (s_lo, s_hi) in enumerate(supports)
            if max(a[0], s_lo) < min(b[0], s_hi)
        ]
        self._level = np.array([j for j, _, _ in pairs], dtype=np.intp)
        self._x0 = np.array([a[0] for _, a, _ in pairs])
        self._y0 = np.array([a[1] for _, a, _ in pairs])
        self._x1 = np.array([b[0] for _, _, b in pairs])
        self._run = np.array([(b[0] - a[0]) / (b[1] - a[1]) for _, a, b in pairs])
        self._points = len(self._static) + len(pairs)
        # One sample in plain Python (centroid): the tables of each group of overlapping
        # sets, and a getter of the group's levels (a tuple even for one set).
        self._middle = 0.5 * (lo + hi)
        groups = _overlaps(_linear_pieces(outlines, self._static.tolist()), len(outlines))
        self._groups = None
        if groups is not None:
            self._groups = [
                (itemgetter(*members, members[0]), *_bands(h, self._middle, len(members) % 2 == 1))
                for members, h in groups
            ]

    @property
    def columns(self) -> int:
        """Work per input row, to size the chunks of a batch."""
        return max(1, 2 * len(self._shifts) * self._points)

    def defuzzify(self, levels: FloatArray, method: DefuzzMethod, fallback: float) -> FloatArray:
        """Crisp outputs ``(B,)`` for clipping levels ``levels`` ``(B, K)``, one per set."""
        rows, n_static = levels.shape[0], len(self._static)
        points = np.empty((rows, self._points))
        points[:, :n_static] = self._static
        # A sloped piece meets W_j at x0 + (W_j - y0) dx / dy; clipped to the piece, a
        # miss only repeats one of its ends, which is already a candidate.
        crossing = points[:, n_static:]
        np.subtract(levels[:, self._level], self._y0, out=crossing)
        crossing *= self._run
        crossing += self._x0
        np.maximum(crossing, self._x0, out=crossing)
        np.minimum(crossing, self._x1, out=crossing)
        points.sort(axis=1)
        left = points[:, :-1]
        width = points[:, 1:] - left
        gauss = np.empty((rows, 2, width.shape[1]))
        np.multiply(width, 0.5 - _HALF_GAUSS, out=gauss[:, 0])
        np.multiply(width, 0.5 + _HALF_GAUSS, out=gauss[:, 1])
        gauss += left[:, None, :]
        mu = np.interp(gauss + self._shifts, self._xp, self._fp)
        np.minimum(mu, levels.T[:, :, None, None], out=mu)
        mu = mu.max(axis=0)
        if method == "centroid":
            area = (width * (mu[:, 0] + mu[:, 1])).sum(axis=1)
            moment = (width * (gauss * mu).sum(axis=1)).sum(axis=1)
            return _ratio(moment, area, fallback)
        mean, change = 0.5 * (mu[:, 0] + mu[:, 1]), (0.5 * np.sqrt(3.0)) * (mu[:, 1] - mu[:, 0])
        return _by_segments(left, width, mean - change, mean + change, method, fallback)

    def centroid(self, levels: Sequence[float], fallback: float) -> float:
        """Centroid of one sample, exact, in plain Python: :meth:`defuzzify` for one row.

        ``levels`` are the clipping levels ``W_k``, one per set; ``fallback`` is returned
        for an empty set. By inclusion-exclusion of max and min, the aggregate is
        ``mu = max_k min(W_k, mu_k) = sum_S (-1)^(|S| + 1) min(W_S, h_S)`` over the groups
        ``S`` of sets that overlap, with ``W_S = min_(k in S) W_k`` and the static
        ``h_S = min_(k in S) mu_k``. The area and first moment of ``min(c, h)`` are
        ``int_0^c |{h > t}| dt`` and ``int_0^c int_{h > t} y dy dt``, polynomials in ``c``
        between the heights of ``h``'s vertices, tabulated at construction
        (:func:`_bands`); the centroid is their ratio. A system with more than
        :data:`_MAX_GROUPS` groups uses :meth:`defuzzify` instead.
        """
        if self._groups is None:
            return float(self.defuzzify(np.array([levels], dtype=float), "centroid", fallback)[0])
        area = moment = 0.0
        for get, starts, bands in self._groups:
            c = min(get(levels))
            if c > 0.0:
                t, a, m, a0, a1, m0, m1, m2 = bands[bisect_left(starts, c) - 1]
                d = c - t
                area += a + d * (a0 + d * a1)
                moment += m + d * (m0 + d * (m1 + d * m2))
        return self._middle + moment / area if area > 0.0 else fallback


def _linear_pieces(
    outlines: Sequence[Sequence[tuple[float, float]]], static: Sequence[float]
) -> list[_Piece]:
    """List the sets on each interval ``[x0, x1]`` between consecutive static candidates.

    Every set is linear there, from ``mu_k(x0+)`` to ``mu_k(x1-)``; the sets not zero
    there are listed highest first (the candidates include every crossing, so the
    order holds on the whole interval). Values at vertices are the vertices' own, and
    the others are interpolated from the lower end of the outline's segment, so that
    a foot is exactly 0 and a value near it is accurate relative to its size (which a
    clipping level close to 0 needs).
    """
    pieces = []
    for x0, x1 in zip(static[:-1], static[1:], strict=True):
        middle = 0.5 * (x0 + x1)
        lines = []
        for k, outline in enumerate(outlines):
            for (u0, v0), (u1, v1) in zip(outline[:-1], outline[1:], strict=True):
                if u0 <= middle < u1:
                    y0, y1 = (_on_segment(x, u0, v0, u1, v1) for x in (x0, x1))
                    if y0 > 0.0 or y1 > 0.0:
                        lines.append((k, y0, y1))
                    break
        lines.sort(key=lambda line: -(line[1] + line[2]))
        pieces.append((x0, x1, tuple(lines)))
    return pieces


def _on_segment(x: float, u0: float, v0: float, u1: float, v1: float) -> float:
    """Evaluate the line through ``(u0, v0)`` and ``(u1, v1)`` at ``x``, from its lower end."""
    if x == u0 or x == u1:
        return v0 if x == u0 else v1
    u, v = (u0, v0) if v0 <= v1 else (u1, v1)
    return v + (v1 - v0) / (u1 - u0) * (x - u)


def _overlaps(
    pieces: Sequence[_Piece], n_sets: int
) -> list[tuple[tuple[int, ...], list[_Segment]]] | None:
    """Find every group of sets whose minimum ``h`` is not zero, with ``h`` on its intervals.

    ``h`` is given as segments ``(x0, x1, h(x0+), h(x1-))``; ``None`` if there are more
    than :data:`_MAX_GROUPS` groups.
    """
    rank = [{line[0]: p for p, line in enumerate(lines)} for _, _, lines in pieces]
    # A group and, on each interval where all its sets are not zero, the lowest's rank.
    stack: list[tuple[tuple[int, ...], list[tuple[int, int]]]] = [
        ((k,), [(i, r[k]) for i, r in enumerate(rank) if k in r]) for k in reversed(range(n_sets))
    ]
    groups: list[tuple[tuple[int, ...], list[_Segment]]] = []
    while stack:
        members, lowest = stack.pop()
        if not lowest:
            continue
        if len(groups) == _MAX_GROUPS:
            return None
        h = []
        for i, p in lowest:
            x0, x1, lines = pieces[i]
            h.append((x0, x1, lines[p][1], lines[p][2]))
        groups.append((members, h))
        for j in reversed(range(members[-1] + 1, n_sets)):
            stack.append(
                ((*members, j), [(i, max(p, rank[i][j])) for i, p in lowest if j in rank[i]])
            )
    return groups


def _bands(
    h: Sequence[_Segment], middle: float, odd: bool
) -> tuple[tuple[float, ...], tuple[_Band, ...]]:
    """Tabulate ``A(c) = int min(c, h)`` and ``M(c) = int (y - middle) min(c, h) dy``.

    ``h`` is linear on each segment ``(x0, x1, h(x0+), h(x1-))``. Between consecutive
    heights ``t`` of its vertices, the set ``{h > t}`` is bounded by ends ``x(t)``
    linear in ``t`` (a segment that rises through ``t`` starts it, one that falls ends
    it), so its length is linear and ``int_{h > t} (y - middle) dy = sum +-(x(t) -
    middle)^2 / 2`` quadratic in ``t``: with ``d = c - t``, ``A = a + d (a0 + a1 d)`` and
    ``M = m + d (m0 + d (m1 + m2 d))``. Returns the band starts and the rows ``(t, a, m,
    a0, a1, m0, m1, m2)``, negated unless ``odd`` (the sign of a group in the
    inclusion-exclusion); the last band starts at the peak, where both stop growing.
    """
    heights = sorted({0.0, *(y for _, _, y0, y1 in h for y in (y0, y1))})
    sign = 1.0 if odd else -1.0
    area = moment = 0.0
    rows: list[_Band] = []
    for t, top in zip(heights[:-1], heights[1:], strict=True):
        # |{h > t + d}| = a0 + a1 d and its moment m0 + m1 d + m2 d^2: each segment adds
        # its part [p, q] of {h > t}, whose moving end (if any) is x + s run d.
        a0 = a1 = m0 = m1 = m2 = 0.0
        for x0, x1, y0, y1 in h:
            if min(y0, y1) >= top:  # above the whole band
                p, q, s = x0, x1, 0.0
            elif max(y0, y1) > t:  # crosses the band
                run = (x1 - x0) / (y1 - y0)
                x = x0 + (t - y0) * run
                p, q, s = (x, x1, -1.0) if y1 > y0 else (x0, x, 1.0)
                a1 += s * run
                m1 += s * (x - middle) * run
                m2 += s * 0.5 * run * run
            else:
                continue
            a0 += q - p  # lengths from the coordinates themselves, moment arms from middle
            m0 += 0.5 * (q - p) * ((p - middle) + (q - middle))
        a1, m1, m2 = 0.5 * a1, 0.5 * m1, m2 / 3.0  # integrated over d
        rows.append(
            (t, sign * area, sign * moment, sign * a0, sign * a1, sign * m0, sign * m1, sign * m2)
        )
        d = top - t
        area += d * (a0 + d * a1)
        moment += d * (m0 + d * (m1 + d * m2))
    rows.append((heights[-1], sign * area, sign * moment, 0.0, 0.0, 0.0, 0.0, 0.0))
    return tuple(row[0] for row in rows), tuple(rows)


def _ratio(numerator: FloatArray, denominator: FloatArray, fallback: float) -> FloatArray:
    """``numerator / denominator``, or ``fallback`` where ``denominator`` is not > 0."""
    out = np.full(numerator.shape, fallback)
    return np.divide(numerator, denominator, out=out, where=denominator > 0.0)


def _outline(
    vertices: Sequence[tuple[float, float]], lo: float, hi: float
) -> list[tuple[float, float]]:
    """Outline a set on ``[lo, hi]``: points ``(x, mu)`` joined by lines, ``x`` increasing.

    A shoulder's jump (from 0 to its peak) is two points at the same ``x``. The first
    point is at ``lo`` (limit from the right), the last at ``hi`` (limit from the left).
    """
    points = list(vertices)
    if points[0][1] != 0.0:
        points.insert(0, (points[0][0], 0.0))
    if points[-1][1] != 0.0:
        points.append((points[-1][0], 0.0))
    points = [(min(lo, points[0][0]) - 1.0, 0.0), *points, (max(hi, points[-1][0]) + 1.0, 0.0)]

    def value(x: float, from_right: bool) -> float:
        for (x0, y0), (x1, y1) in zip(points[:-1], points[1:], strict=True):
            if (x0 <= x < x1) if from_right else (x0 < x <= x1):
                return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
        return 0.0

    inside = [(x, y) for x, y in points if lo < x < hi]
    return [(lo, value(lo, True)), *inside, (hi, value(hi, False))]


def _intersection(
    a: tuple[float, float], b: tuple[float, float], c: tuple[float, float], d: tuple[float, float]
) -> float | None:
    """``x`` where segments ``ab`` and ``cd`` (graphs over x) cross inside both, if any."""
    s_ab = (b[1] - a[1]) / (b[0] - a[0])
    s_cd = (d[1] - c[1]) / (d[0] - c[0])
    if s_ab == s_cd:
        return None
    x = (c[1] - a[1] + s_ab * a[0] - s_cd * c[0]) / (s_ab - s_cd)
    return x if max(a[0], c[0]) < x < min(b[0], d[0]) else None
