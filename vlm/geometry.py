"""Flat planforms and their panel grids.

A :class:`Wing` is a frozen description of a flat, zero-thickness planform in the *apex
frame*: x forward along the root chord with the apex (or the leading edge of a rectangular
wing) at x = 0, so the wing lies at -c <= x <= 0; y to starboard; z down.  The wing lies in
z = 0.  Lengths in metres.

Panels are quadrilaterals given as four node indices in loop order (front-left,
front-right, rear-right, rear-left, "left" meaning smaller y), which orients every panel
normal along +z; a triangle repeats one node.  Every panel edge carries a kind
(:data:`INTERIOR`, :data:`LEADING`, :data:`TRAILING`, :data:`SIDE`, :data:`FRONT`) that the
solver uses to decide where free vortex sheets leave the wing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _checks

INTERIOR, LEADING, TRAILING, SIDE, FRONT = 0, 1, 2, 3, 4
EDGE_KIND_NAMES = {INTERIOR: "interior", LEADING: "leading", TRAILING: "trailing", SIDE: "side", FRONT: "front"}


@dataclass(frozen=True, eq=False)
class Wing:
    """A flat planform with its panel grid (apex frame, metres).

    Attributes
    ----------
    name : str
        Human-readable description.
    root_chord, span, area : float
        Reference chord c (root chord), span b and planform area S, m and m^2.
    row_chord : float
        Chordwise panel length, m (uniform over the wing); the classical wake spacing.
    nodes : ndarray, shape (n_nodes, 3)
        Grid nodes in the apex frame, m.
    panels : ndarray of int, shape (n_panels, 4)
        Node indices in loop order (normal +z); a triangle repeats a node.
    edge_kind : ndarray of int, shape (n_panels, 4)
        Kind of edge ``panels[i, e] -> panels[i, (e + 1) % 4]``.
    outline : ndarray, shape (n_vertices, 2)
        Planform outline (x, y) in the apex frame, counter-clockwise in (x, y).
    parameters : dict
        The constructor arguments, for reproducibility (table files record them).
    moment_reference : float
        Moment reference point, x / c aft of the apex on the root chord (default 0.5, the
        paper's).  It is the origin of the solver's body axes: moments are taken about it and
        prescribed rotations turn about it, as AVL's Xref does.  ``dataclasses.replace(wing,
        moment_reference=h)`` gives the same lattice about another point.
    """

    name: str
    root_chord: float
    span: float
    area: float
    row_chord: float
    nodes: np.ndarray
    panels: np.ndarray
    edge_kind: np.ndarray
    outline: np.ndarray
    parameters: dict = field(default_factory=dict)
    moment_reference: float = 0.5

    def __post_init__(self):
        object.__setattr__(
            self,
            "moment_reference",
            _checks.real(
                "moment_reference",
                self.moment_reference,
                -10.0,
                10.0,
                low_open=True,
                high_open=True,
                what=" (x / c aft of the apex)",
            ),
        )
        for arr in (self.nodes, self.panels, self.edge_kind, self.outline):
            arr.setflags(write=False)

    @property
    def n_panels(self) -> int:
        return int(self.panels.shape[0])

    @property
    def aspect_ratio(self) -> float:
        return self.span**2 / self.area

    def panel_areas(self) -> np.ndarray:
        """Panel areas, m^2 (shoelace formula on the node loop)."""
        p = self.nodes[self.panels][..., :2]
        x, y = p[..., 0], p[..., 1]
        return 0.5 * np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1)

    def contains(self, x, y) -> np.ndarray:
        """True where apex-frame points (x, y) lie strictly inside the planform outline."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        inside = np.zeros(np.broadcast(x, y).shape, dtype=bool)
        vx, vy = self.outline[:, 0], self.outline[:, 1]
        n = len(vx)
        for i in range(n):
            x1, y1, x2, y2 = vx[i], vy[i], vx[(i + 1) % n], vy[(i + 1) % n]
            crosses = (y1 > y) != (y2 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xint = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            inside ^= crosses & (x < xint)
        return inside

    def describe(self) -> dict:
        """JSON-friendly description (what table files and the CLI record)."""
        return {
            "name": self.name,
            "root_chord": self.root_chord,
            "span": self.span,
            "area": self.area,
            "n_panels": self.n_panels,
            **{k: v for k, v in self.parameters.items()},
            "moment_reference": self.moment_reference,
        }


def _delta_grid(rows: int, le_rows: int, dx: float, dy: float):
    """Nodes, panels and edge kinds of the delta grid (apex frame): a square grid of ``rows``
    rows cut by the leading edges over the first ``le_rows`` rows (row k holding k panels per
    side, the outermost a triangle whose hypotenuse is the leading edge), and holding
    ``le_rows`` panels per side behind them, closed by streamwise side edges."""
    index = {}
    nodes = []
    for i in range(rows + 1):
        w = min(i, le_rows)
        for j in range(-w, w + 1):
            index[i, j] = len(nodes)
            nodes.append((-i * dx, j * dy, 0.0))

    panels, kinds = [], []
    for k in range(1, rows + 1):
        rear = TRAILING if k == rows else INTERIOR
        cut = k > le_rows  # a row behind the leading edges: square panels, a side edge outboard
        width = le_rows if cut else k
        for m in range(width, 0, -1):  # port side, outboard to inboard
            if m == k:  # triangle: LE from (k, -k) to (k-1, -(k-1))
                panels.append((index[k, -k], index[k - 1, -(k - 1)], index[k, -(k - 1)], index[k, -k]))
                kinds.append((LEADING, INTERIOR, rear, INTERIOR))
            else:
                panels.append((index[k - 1, -m], index[k - 1, -m + 1], index[k, -m + 1], index[k, -m]))
                kinds.append((INTERIOR, INTERIOR, rear, SIDE if cut and m == width else INTERIOR))
        for m in range(1, width + 1):  # starboard side, inboard to outboard
            if m == k:  # triangle: LE from (k-1, k-1) to (k, k)
                panels.append((index[k - 1, k - 1], index[k, k], index[k, k], index[k, k - 1]))
                kinds.append((LEADING, INTERIOR, rear, INTERIOR))
            else:
                panels.append((index[k - 1, m - 1], index[k - 1, m], index[k, m], index[k, m - 1]))
                kinds.append((INTERIOR, SIDE if cut and m == width else INTERIOR, rear, INTERIOR))
    return np.array(nodes, dtype=float), np.array(panels, dtype=np.int64), np.array(kinds, dtype=np.int64)


#: Chordwise rows of the default delta lattice (110 panels): its separated loads lie within 4 %
#: (CN) and 0.02 c (centre of pressure) of the twice-refined lattice's, and ``python -m
#: scenarios.paper`` runs on it in under half a minute on two cores (docs/method.md, "The
#: default lattice").
DEFAULT_ROWS = 10
#: Chordwise rows of Katz & Schiff's own lattice (30 panels): the paper's preset.
PAPER_ROWS = 5


def delta_wing(
    aspect_ratio: float = 1.0, rows: int = DEFAULT_ROWS, root_chord: float = 1.0, moment_reference: float = 0.5
) -> Wing:
    """Flat delta wing: a square grid cut by the leading edges, as in the paper.

    The root chord is divided into ``rows`` equal chordwise rows and the half span into
    ``rows`` equal strips; row k (k = 1 .. rows, from the apex) holds k panels per side, the
    outermost a triangle whose hypotenuse is the leading edge.  The default ``rows=10``
    (:data:`DEFAULT_ROWS`) gives 110 panels; ``rows=5`` (:data:`PAPER_ROWS`) the 30 panels of
    Katz & Schiff (and Katz 1984); ``rows=20`` gives 420.

    Parameters
    ----------
    aspect_ratio : float
        b^2 / S (> 0).  Aspect ratio 1 has leading-edge sweep atan(4) = 75.96 deg.
    rows : int
        Chordwise rows (>= 1).
    root_chord : float
        Root chord c, m (> 0).
    moment_reference : float
        Moment reference point and centre of the rotations, x / c aft of the apex (default
        0.5, the paper's; :attr:`Wing.moment_reference`).
    """
    aspect_ratio = _checks.positive("aspect_ratio", aspect_ratio)
    rows = _checks.integer("rows", rows, 1)
    c = _checks.positive("root_chord", root_chord)
    b = aspect_ratio * c / 2.0
    n = rows
    dx, dy = c / n, 0.5 * b / n
    nodes, panels, kinds = _delta_grid(n, n, dx, dy)

    outline = np.array([(0.0, 0.0), (-c, -b / 2), (-c, b / 2)])
    return Wing(
        name=f"delta wing, AR {aspect_ratio:g}, {n} rows ({n * (n + 1)} panels)",
        root_chord=c,
        span=b,
        area=0.5 * b * c,
        row_chord=dx,
        nodes=nodes,
        panels=panels,
        edge_kind=kinds,
        outline=outline,
        parameters={"planform": "delta", "aspect_ratio": aspect_ratio, "rows": n, "root_chord": c},
        moment_reference=moment_reference,
    )


def cropped_delta_wing(
    leading_edge_sweep: float = float(np.arctan(4.0)),
    taper: float = 0.2,
    rows: int = 5,
    root_chord: float = 1.0,
    moment_reference: float = 0.5,
) -> Wing:
    """Flat cropped delta wing: a delta whose tips are cut by streamwise side edges.

    The leading edges run from the apex, swept by ``leading_edge_sweep``, over the first
    (1 - taper) rows; from there the side edges (kind :data:`SIDE`) run streamwise to the
    trailing edge, so the tip chord is ``taper`` times the root chord.  The grid is the delta
    wing's (a square grid cut by the leading edges, row k holding k panels per side) with the
    rows behind the leading edges' end holding as many panels as the last leading-edge row.

    Parameters
    ----------
    leading_edge_sweep : float
        Sweep of the leading edges, rad, in (0, pi/2).  Default atan(4) (75.96 deg, the AR 1
        delta's).
    taper : float
        Tip chord / root chord, in [0, 1).  (1 - taper) * rows must be a whole number of rows
        (at least 1); taper 0 gives the delta wing of :func:`delta_wing`.
    rows : int
        Chordwise rows (>= 1).
    root_chord : float
        Root chord c, m (> 0).
    moment_reference : float
        Moment reference point and centre of the rotations, x / c aft of the apex (default
        0.5, the paper's; :attr:`Wing.moment_reference`).
    """
    sweep = _checks.real(
        "leading_edge_sweep",
        leading_edge_sweep,
        0.0,
        np.pi / 2,
        low_open=True,
        high_open=True,
        what=" of radians (degrees given? use numpy.radians)",
    )
    rows = _checks.integer("rows", rows, 1)
    c = _checks.positive("root_chord", root_chord)
    taper = _checks.real("taper (tip chord / root chord)", taper, 0.0, 1.0, high_open=True)
    le_rows_exact = (1.0 - taper) * rows
    le_rows = round(le_rows_exact)
    if le_rows < 1 or abs(le_rows - le_rows_exact) > 1e-9:
        raise ValueError(
            f"(1 - taper) * rows must be a whole number >= 1 of rows, got (1 - {taper}) * {rows} = "
            f"{le_rows_exact:.6g}; e.g. taper {1 - max(1, round(le_rows_exact)) / rows:.6g} with {rows} rows"
        )
    dx = c / rows
    dy = dx / np.tan(sweep)
    semispan = le_rows * dy
    nodes, panels, kinds = _delta_grid(rows, le_rows, dx, dy)

    x_tip = -le_rows * dx
    outline = np.array([(0.0, 0.0), (x_tip, -semispan), (-c, -semispan), (-c, semispan), (x_tip, semispan)])
    b = 2.0 * semispan
    return Wing(
        name=f"cropped delta wing, sweep {np.degrees(sweep):.4g} deg, taper {taper:g}, {rows} rows ({panels.shape[0]} panels)",
        root_chord=c,
        span=b,
        area=semispan * c * (1.0 + taper),
        row_chord=dx,
        nodes=nodes,
        panels=panels,
        edge_kind=kinds,
        outline=outline,
        parameters={
            "planform": "cropped delta",
            "leading_edge_sweep": sweep,
            "taper": taper,
            "rows": rows,
            "root_chord": c,
        },
        moment_reference=moment_reference,
    )


def rectangular_wing(
    aspect_ratio: float, rows: int = 4, columns: int = 13, chord: float = 1.0, moment_reference: float = 0.5
) -> Wing:
    """Flat rectangular wing of ``rows`` x ``columns`` equal panels.

    The leading edge (kind :data:`FRONT`, never separating) lies at x = 0, the trailing edge at
    x = -chord, the side edges (kind :data:`SIDE`) at y = +-b/2 with b = aspect_ratio * chord.
    ``moment_reference`` is x / c aft of the leading edge (default 0.5, mid-chord;
    :attr:`Wing.moment_reference`).
    """
    aspect_ratio = _checks.positive("aspect_ratio", aspect_ratio)
    rows = _checks.integer("rows", rows, 1)
    columns = _checks.integer("columns", columns, 1)
    c = _checks.positive("chord", chord)
    b = aspect_ratio * c
    dx, dy = c / rows, b / columns
    nodes = [(-i * dx, -b / 2 + j * dy, 0.0) for i in range(rows + 1) for j in range(columns + 1)]

    def idx(i, j):
        return i * (columns + 1) + j

    panels, kinds = [], []
    for i in range(1, rows + 1):
        for j in range(1, columns + 1):
            panels.append((idx(i - 1, j - 1), idx(i - 1, j), idx(i, j), idx(i, j - 1)))
            kinds.append(
                (
                    FRONT if i == 1 else INTERIOR,
                    SIDE if j == columns else INTERIOR,
                    TRAILING if i == rows else INTERIOR,
                    SIDE if j == 1 else INTERIOR,
                )
            )
    outline = np.array([(0.0, b / 2), (0.0, -b / 2), (-c, -b / 2), (-c, b / 2)])
    return Wing(
        name=f"rectangular wing, AR {aspect_ratio:g}, {rows}x{columns} panels",
        root_chord=c,
        span=b,
        area=b * c,
        row_chord=dx,
        nodes=np.array(nodes, dtype=float),
        panels=np.array(panels, dtype=np.int64),
        edge_kind=np.array(kinds, dtype=np.int64),
        outline=outline,
        parameters={
            "planform": "rectangular",
            "aspect_ratio": aspect_ratio,
            "rows": rows,
            "columns": columns,
            "chord": c,
        },
        moment_reference=moment_reference,
    )
