"""The case: one frozen model per TOML table, validated at load.

Every table rejects unknown keys; every bound names the key in the error. Cross-table checks
(a surface above the domain, gauges outside the flume, particles coarser than cells) live in
``Case._check_geometry`` so they run once the whole tree is known.
"""
from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator


# mesh.diagonal = "switching": steps per turn when the case gives none (T/16 at Δt = T/800)
SWITCH_STEPS = 50
# the physically sane ranges the case is held to (m, kg/m³, m/s², ρ_air/ρ_water)
DOMAIN_RANGE = (1e-3, 1e5)
RHO_WATER_RANGE = (1.0, 1e5)
DENSITY_RATIO_RANGE = (1e-6, 0.9)   # down to 1.1:1 (the balanced step is tested at 1.2:1)
GRAVITY_RANGE = (1e-2, 1e3)
# the memory a run takes, per particle and per cell (B; the particle arrays, the transfer's
# and the shift's work arrays, the sorted copies; the mesh, its operators and the pressure
# factorisation)
BYTES_PER_PARTICLE = 400
BYTES_PER_CELL = 3000


# the most lattice points the water-body checks list (a finer lattice is sampled coarser)
LATTICE_CHECK_POINTS = 4e6
# the most steps a run may plan (a year of steps at 30 ms each)
MAX_STEPS = 1e9
# the wavemaker's kd (linear dispersion) and smallest height over the depth it accepts
KD_RANGE = (0.01, 50.0)
MIN_RELATIVE_HEIGHT = 1e-3
MAX_TRAIN_HEIGHT = 0.78             # depth-limited breaking, H/d (McCowan)
MAX_REPEATS_PER_PEAK = 1e5          # an irregular signal's duration over its peak period


def _omega_root(kd: float) -> float:
    """ω √(d/g) of the linear wave with this kd: √(kd tanh kd)."""
    return math.sqrt(kd * math.tanh(kd))


def machine_memory() -> int | None:
    """The machine's physical memory (B), None where it cannot be read."""
    import os

    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return None


# a crossed mesh's triangles hold a quarter of a rectangle: with fewer seeded particles than
# this in each the flow blows up (docs/development/wave-trains.md, "crossed")
CROSSED_MIN_PER_CELL = 6


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class Domain(_Table):
    """Rectangular flume [0, length] × [0, height] (m); the water and air fill it above the bed
    (``[bed]``, flat at y = 0 by default)."""

    length: float = Field(gt=0, description="flume length (m)")
    height: float = Field(gt=0, description="flume height, bed to top (m)")

    @model_validator(mode="after")
    def _sizes(self) -> "Domain":
        for k in ("length", "height"):
            v = getattr(self, k)
            if not (DOMAIN_RANGE[0] <= v <= DOMAIN_RANGE[1]):
                raise ValueError(f"domain.{k} = {v!r} m is outside {DOMAIN_RANGE[0]:g} to "
                                 f"{DOMAIN_RANGE[1]:g} m (a laboratory flume to a stretch of "
                                 "coast); give the size in metres")
        return self


class Mesh(_Table):
    """Background mesh. ``structured``: nx × ny rectangles, each split in two triangles (four
    with ``diagonal = "crossed"``).
    ``file``: triangles read from ``file`` (gmsh .msh or any format meshio reads; a relative
    path is read from the case file's folder, else the working directory); boundary edges are
    tagged by physical line groups bed/left/right/top, else by geometry (``wavetank.mesh.read``).
    ``gmsh``: an unstructured, boundary-fitted triangle mesh of the domain above the bed built
    by gmsh (``wavetank.mesh.gmsh_mesh``) with cells of edge ``size``, optionally ``size_surface``
    within ``surface_band`` of the still-water line.
    A ``structured`` mesh with ``size_surface`` has rows of that height within ``surface_band``
    of the still-water line (the line on a row of nodes, the band rounded up to whole rows) and
    rows of about domain.height / ny below and above (``wavetank.mesh.structured.graded_rows``).
    Keep the particle rows commensurate with the band's rows (size_surface a whole multiple of
    particles.spacing), or a still tank starts to stir.
    """

    kind: Literal["structured", "file", "gmsh"] = Field("structured",
            description="how the mesh is made: 'structured' (nx × ny rectangles), 'file' "
                        "(triangles read from mesh.file) or 'gmsh' (a boundary-fitted mesh "
                        "above the bed, cells of mesh.size)")
    nx: int | None = Field(None, gt=0, le=100_000, description="cells along x (structured)")
    ny: int | None = Field(None, gt=0, le=100_000, description="cells along y (structured)")
    diagonal: Literal["right", "left", "alternate", "crossed", "switching"] = Field(
        "right",
            description="structured: how each rectangle is split. 'right' (the paper's): "
                        "bottom-left to top-right; 'left': the other one; 'alternate': a "
                        "checkerboard; 'crossed': four triangles about a centre node (needs 6 "
                        "or more particles per triangle); 'switching': 'right' and 'left' take"
                        " turns every switch_steps steps so their direction biases cancel. Use"
                        " 'right' for kd ≤ 1 and 'switching' for kd ≥ 2 (see Resolution and "
                        "accuracy)")
    switch_steps: int | None = Field(None, ge=1, le=10_000_000,
            description="with diagonal = 'switching': steps on one split before the other "
                        "takes over (default 50). Keep a turn near T/16: much longer turns "
                        "force the wave's harmonics, much shorter ones cost energy; with a "
                        "regular or irregular wavemaker and a fixed step a turn longer than "
                        "T/8 is refused")
    file: str | None = Field(None, min_length=1, description="mesh file for kind = 'file'")
    size: float | None = Field(None, gt=0, description="gmsh: target cell size, the "
                               "triangles' edge length (m)")
    size_surface: float | None = Field(None, gt=0, description="cell size near the "
                                       "still-water line (m); gmsh: the triangles' edge "
                                       "(default mesh.size), structured: the rows' height")
    surface_band: float | None = Field(None, gt=0, description="half-height (m) of the band "
                                       "about the still-water line meshed at size_surface "
                                       "(gmsh grades back to mesh.size over another band); "
                                       "default 0.25 × domain.height")

    @model_validator(mode="after")
    def _needs(self) -> "Mesh":
        gmsh_keys = [k for k in ("size", "size_surface", "surface_band")
                     if getattr(self, k) is not None]
        if self.kind != "gmsh" and "size" in gmsh_keys:
            raise ValueError(f"mesh.size = {self.size!r} is only used with mesh.kind = 'gmsh' "
                             "(a structured mesh takes mesh.nx and mesh.ny); set mesh.kind = "
                             "\"gmsh\" or remove mesh.size")
        if self.kind == "file" and gmsh_keys:
            k = gmsh_keys[0]
            raise ValueError(f"mesh.{k} = {getattr(self, k)!r} does not apply to mesh.kind = "
                             "'file' (the file sets the cells); remove it")
        if self.kind == "gmsh":
            if self.size is None:
                raise ValueError("missing required key 'mesh.size': mesh.kind = 'gmsh' needs "
                                 "mesh.size = the target cell size in m (e.g. 0.03)")
            for k in ("nx", "ny", "file"):
                if getattr(self, k) is not None:
                    raise ValueError(f"mesh.{k} = {getattr(self, k)!r} does not apply to "
                                     "mesh.kind = 'gmsh' (mesh.size sets the cells); remove it")
            if self.size_surface is not None and self.size_surface > self.size:
                raise ValueError(f"mesh.size_surface = {self.size_surface} is coarser than "
                                 f"mesh.size = {self.size}; the band at the surface is meant "
                                 "to be finer: use size_surface ≤ size")
            if self.surface_band is not None and self.size_surface is None:
                raise ValueError(f"mesh.surface_band = {self.surface_band} needs "
                                 "mesh.size_surface (the cell size in the band); add it or "
                                 "remove mesh.surface_band")
            return self
        if self.kind == "structured":
            missing = [k for k in ("nx", "ny") if getattr(self, k) is None]
            if missing:
                raise ValueError(f"missing required key 'mesh.{missing[0]}': mesh.kind = "
                                 "'structured' needs mesh.nx and mesh.ny (cells along x and y)")
            if self.file is not None:
                raise ValueError(f"mesh.file = {self.file!r} is only read with mesh.kind = "
                                 "'file'; set mesh.kind = \"file\" or remove mesh.file")
            if self.surface_band is not None and self.size_surface is None:
                raise ValueError(f"mesh.surface_band = {self.surface_band} needs "
                                 "mesh.size_surface (the rows' height in the band); add it or "
                                 "remove mesh.surface_band")
        else:
            if self.file is None:
                raise ValueError("missing required key 'mesh.file': mesh.kind = 'file' needs "
                                 "mesh.file = \"path/to/mesh.msh\"")
            for k in ("nx", "ny"):
                if getattr(self, k) is not None:
                    raise ValueError(f"mesh.{k} = {getattr(self, k)!r} does not apply to "
                                     "mesh.kind = 'file' (the file sets the cells); remove it")
        return self


class Fluid(_Table):
    rho_water: float = Field(1000.0, gt=0,
            description="water density (kg/m³)")
    rho_air: float = Field(1.0, gt=0,
            description="air density (kg/m³); the air is simulated as a second fluid above the"
                        " water")
    gravity: float = Field(9.81, ge=0,
            description="gravitational acceleration g (m/s²), acting in −y")

    @model_validator(mode="after")
    def _sane(self) -> "Fluid":
        lo, hi = RHO_WATER_RANGE
        if not (lo <= self.rho_water <= hi):
            raise ValueError(f"fluid.rho_water = {self.rho_water!r} kg/m³ is not a liquid's "
                             f"density; use {lo:g} to {hi:g} kg/m³ (water: 1000)")
        r = self.rho_air / self.rho_water
        lo, hi = DENSITY_RATIO_RANGE
        if not (lo <= r <= hi):
            raise ValueError(f"fluid.rho_air = {self.rho_air!r} kg/m³ is {r:.3g} × "
                             f"fluid.rho_water = {self.rho_water!r}: the fluid above the "
                             f"water must be lighter, {lo:g} to {hi:g} times its density "
                             f"(air over water: 0.0012); use rho_air between "
                             f"{lo * self.rho_water:.3g} and {hi * self.rho_water:.3g}")
        lo, hi = GRAVITY_RANGE
        if not (lo <= self.gravity <= hi):
            raise ValueError(f"fluid.gravity = {self.gravity!r} m/s² is outside {lo:g} to "
                             f"{hi:g}: the waves, the wave theories of the paddle and the "
                             "analyses, the time step's gravity bound and the guard need "
                             "g > 0 (Earth: 9.81)")
        return self


class Water(_Table):
    """One body of water at t = 0 (``[[initial.water]]``), besides or instead of the still
    water below ``initial.depth``: a rectangle ``x = [x0, x1]``, ``y = [y0, y1]`` or a
    ``polygon = [[x, y], ...]`` (a simple polygon, listed in either turn), optionally moving at
    ``velocity = [u, v]``. The seeding lattice's points inside it are water; the part of it
    below a ``[bed]`` is ground, not water."""

    x: list[float] | None = Field(None, min_length=2, max_length=2,
            description="rectangle: [x0, x1] (m), x0 < x1; with water.y")
    y: list[float] | None = Field(None, min_length=2, max_length=2,
            description="rectangle: [y0, y1] (m) above y = 0, y0 < y1; with water.x")
    polygon: list[list[float]] | None = Field(None, min_length=3,
            description="[[x, y], ...] (m): the body's outline, 3 or more corners of a simple "
                        "polygon (its edges do not cross); instead of water.x and water.y")
    velocity: list[float] = Field(default_factory=lambda: [0.0, 0.0], min_length=2,
                                  max_length=2,
            description="[u, v] (m/s): the body's velocity at t = 0 (the first pressure solve "
                        "removes any part of it the walls or continuity forbid)")

    @model_validator(mode="after")
    def _shape(self) -> "Water":
        rect = self.x is not None or self.y is not None
        if rect == (self.polygon is not None):
            got = "both are given" if rect else "neither is given"
            raise ValueError("initial.water needs a rectangle (x = [x0, x1] and y = [y0, y1]) or"
                             f" a polygon = [[x, y], ...] ({got}); give exactly one of them")
        if rect:
            for k in ("x", "y"):
                v = getattr(self, k)
                if v is None:
                    other = "y" if k == "x" else "x"
                    raise ValueError(f"initial.water.{other} = {getattr(self, other)} needs "
                                     f"initial.water.{k} = [{k}0, {k}1] as well (a rectangle "
                                     "takes both), or give a polygon instead")
                if not v[0] < v[1]:
                    raise ValueError(f"initial.water.{k} = {v}: the rectangle needs {k}0 < "
                                     f"{k}1; write initial.water.{k} = [{min(v)}, {max(v)}] "
                                     "with the two different")
            return self
        for i, pt in enumerate(self.polygon):
            if len(pt) != 2:
                raise ValueError(f"initial.water.polygon[{i}] = {pt} is not an [x, y] pair; "
                                 "write each corner as [x, y] in m")
        from ..mesh.bodies import self_intersection as polygon_self_crossing
        from ..mesh.bodies import signed_area as polygon_area

        xy = self.outline()
        crossing = polygon_self_crossing(xy)
        if crossing is not None:
            i, j = crossing
            raise ValueError(f"initial.water.polygon = {self.polygon}: edge {i} (corners {i}, "
                             f"{(i + 1) % len(xy)}) crosses edge {j} (corners {j}, "
                             f"{(j + 1) % len(xy)}); list the corners in order around the body"
                             " so that no two edges cross (or split it into two bodies)")
        if abs(polygon_area(xy)) <= 1e-12 * float(np.ptp(xy, axis=0).max() or 1.0) ** 2:
            raise ValueError(f"initial.water.polygon = {self.polygon} encloses no area (its "
                             "corners lie on a line or repeat); give the corners of a region")
        return self

    def outline(self) -> np.ndarray:
        """The body's corners as an (n, 2) array (a rectangle's four, counter-clockwise)."""
        if self.polygon is not None:
            return np.array(self.polygon, dtype=float).reshape(-1, 2)
        (x0, x1), (y0, y1) = self.x, self.y
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)

    def contains(self, pos: np.ndarray) -> np.ndarray:
        """Which of the points ``pos`` (n, 2) lie inside the body."""
        from ..mesh.bodies import points_in_polygon

        return points_in_polygon(pos, self.outline())


class Initial(_Table):
    """Initial free surface η0(x) = depth + amplitude·cos(2π x / wavelength), fluid at rest,
    and any ``[[initial.water]]`` bodies besides it (a dam-break column, a basin behind a gate).
    Without ``depth`` the flume holds only the bodies (a dry bed elsewhere)."""

    # what a missing [initial] table is told to hold (no single key is required)
    MISSING_HINT: ClassVar[str] = "depth (or [[initial.water]] bodies)"

    depth: float | None = Field(None, gt=0,
            description="still-water depth d (m); may be left out when initial.water gives "
                        "the water (a dry flume), but a wavemaker, a cosine surface, a run-up "
                        "gauge and a mesh band at the surface need it")
    surface: Literal["flat", "cosine"] = Field("flat",
            description="initial free surface: 'flat' (still water at depth) or 'cosine' (η0 ="
                        " d + a cos(kx), the standing-wave test)")
    amplitude: float = Field(0.0, ge=0, description="a in η0 = d + a cos(kx) (m)")
    wavelength: float | None = Field(None, gt=0,
            description="wavelength 2π/k of the initial cosine (m); default: 2 × domain.length")
    water: list[Water] = Field(default_factory=list,
            description="[[initial.water]] bodies of water at t = 0 besides the still water "
                        "(rectangles or polygons, each optionally moving); they may not "
                        "overlap one another")

    @model_validator(mode="after")
    def _some_water(self) -> "Initial":
        if self.depth is None and not self.water:
            raise ValueError("missing required key 'initial.depth': give the still-water depth"
                             " (e.g. initial.depth = 0.5) or the water as [[initial.water]] "
                             "bodies (e.g. x = [0, 0.5], y = [0, 1])")
        if self.depth is None and self.surface == "cosine":
            raise ValueError("initial.surface = 'cosine' is a surface about initial.depth: "
                             "give initial.depth")
        return self

    @property
    def level(self) -> float:
        """The still-water level (m above y = 0): initial.depth, 0 for a flume of bodies only."""
        return self.depth if self.depth is not None else 0.0

    def water_height(self) -> float:
        """A height scale of the water (m): the still-water depth, else the tallest body's
        height above y = 0 (used where an energy or speed scale needs one)."""
        if self.depth is not None:
            return self.depth
        return max(float(w.outline()[:, 1].max()) for w in self.water)

    def wavenumber(self, length: float) -> float:
        wl = self.wavelength if self.wavelength is not None else 2.0 * length
        return 2.0 * math.pi / wl

    def eta0(self, x, length: float):
        """Initial surface height above the bed (m) at x (array-friendly); with no
        initial.depth, 0 (no still water)."""
        import numpy as np

        x = np.asarray(x, dtype=float)
        if self.surface == "flat":
            return np.full_like(x, self.level)
        return self.depth + self.amplitude * np.cos(self.wavenumber(length) * x)

    def bodies(self) -> list[tuple[np.ndarray, tuple[float, float]]]:
        """Each body as (outline (n, 2), velocity (u, v)), for the seeding."""
        return [(w.outline(), (float(w.velocity[0]), float(w.velocity[1]))) for w in self.water]


class Particles(_Table):
    spacing: float = Field(gt=0, description="lattice spacing Δx_p of the seeded particles (m)")
    shift_time: float = Field(0.1, ge=0, description="particle shifting: τ (s) over which "
                              "crowded or sparse particles are spread out again (positions "
                              "only; see wavetank.particles.shifting); 0: off (the paper)")
    shift_surface: Literal["free", "tangential", "water"] = Field(
        "free",
            description="where the shift may move particles: 'free' (any direction, the "
                        "default); 'tangential' (along the free surface only at the surface; "
                        "use it with solver.volume_correction_time for deep water, kd ≥ 2); "
                        "'water' (free, with each vertex's crowding weighted by its water "
                        "fraction: better for single solitary waves, worse for wave trains)")
    shift_slow_time: float = Field(0.0, ge=0,
            description="a slow free shift over this time (s) of the counts low-passed over a "
                        "quarter of it; with shift_surface = 'tangential' it is added to the "
                        "fast shift, with 'free' it replaces it; 0: off")
    shift_carry_velocity: bool = Field(False,
            description="carry the mesh velocity along the shift: a shifted particle's "
                        "velocity gains ũ(x + δ) − ũ(x), so shifting does not move momentum; "
                        "off by default (it did not improve wave trains)")


class Transfer(_Table):
    """Particle ↔ mesh transfer, chosen by name from the registry in ``wavetank.transfer``."""

    scheme: Literal["pic_flip", "pic_flip_adjoint", "xpic_adjoint"] = Field(
        "xpic_adjoint",
            description="particle ↔ mesh transfer: 'pic_flip' (the paper's Eqs. 4–5 and 10), "
                        "'pic_flip_adjoint' (particle → mesh as the transpose of the "
                        "interpolant, cannot create energy), 'xpic_adjoint' (the default: the "
                        "adjoint transfer with XPIC(2) as its PIC part, the least dissipative;"
                        " see The method)")
    pic_fraction: float = Field(0.02, ge=0.0, le=1.0,
            description="α in Eq. 10: the PIC share of the PIC/FLIP blend; more damps particle"
                        " noise and the waves with it")
    weighting: Literal["unweighted", "mass"] = Field(
        "mass", description="pic_flip's P0 velocity fit: 'mass' (ρ-weighted: cell momentum / "
        "cell mass) or 'unweighted' (Eq. 5 as printed, for reproduction); the adjoint "
        "transfers are always mass weighted")
    vertex_weighting: Literal["area", "mass"] = Field(
        "area",
            description="cell → vertex averaging of the interpolant (Fig. 1b): 'area' (the "
                        "default) or 'mass' (ρA-weighted, so a surface vertex takes the "
                        "water's velocity); 'mass' gains energy with the mass-weighted fit")
    vertex_averaging: Literal["area", "moments_inside"] = Field(
        "area",
            description="the geometric weights of that averaging: 'area' (the paper's) or "
                        "'moments_inside' (inside one fluid, weights corrected so the cell "
                        "centroids have no first or cross moment, which removes part of a "
                        "one-diagonal mesh's direction bias); 'area' is the default because "
                        "'moments_inside' makes a standing wave gain energy")


class Solver(_Table):
    project_gradient: bool = Field(True, description="Eq. 12: L2-project (1/ρ)∇p onto P1")
    balance: Literal["none", "hydrostatic", "hydrostatic_level"] = Field(
        "none", description="'hydrostatic': split the pressure into the hydrostatic pressure "
        "of a smoothed density field of the particles and a dynamic remainder that Eq. 8 solves "
        "for, so still water stays exactly still wherever its surface cuts the mesh "
        "(fem/hydrostatic.py); 'hydrostatic_level': the same split with the hydrostatic "
        "pressure of the particles' sharp column water level; 'none': the paper's step")
    projection_weighting: Literal["volume", "mass"] = Field(
        "mass",
            description="Eq. 12's inner product: 'volume' (as printed) or 'mass' (the default:"
                        " ρ-weighted, so the water's correction is not mixed with the air's at"
                        " the surface; solved by Jacobi-CG)")
    pressure_method: Literal["auto", "banded", "superlu"] = Field(
        "auto",
            description="pressure factorisation: 'banded' (Cholesky after reverse "
                        "Cuthill–McKee: fast on flumes, whose band is narrow), 'superlu' "
                        "(sparse LU: any mesh), or 'auto' (banded where the band is narrow, "
                        "SuperLU otherwise)")
    refactor_every: int | None = Field(None, ge=1,
            description="renew the direct pressure factorisation every this many steps and "
                        "solve the steps between by CG preconditioned with it (1: a direct "
                        "solve every step). Default: 1 with the banded factorisation; with "
                        "SuperLU 20 in a closed tank with a fixed mesh, 1 with a wavemaker")
    volume_correction_time: float = Field(0.0, ge=0, description="τ (s): cells whose particles "
                                          "crowd (or thin) relative to their seeding expand (or "
                                          "contract) over τ through the pressure equation; "
                                          "0: off (the paper)")


class Boundaries(_Table):
    """Left, right and bed are free-slip walls. The top is a wall or open (p = 0)."""

    top: Literal["wall", "open"] = Field("wall",
            description="the top boundary: 'wall' (a closed tank: no flow through it) or "
                        "'open' (p = 0; air may leave and is re-seeded); a wavemaker needs "
                        "'open'")
    pressure_reference: list[float] | None = Field(
        None, min_length=2, max_length=2,
        description="[x, y] of the point whose nearest node has p = 0 when the top is a wall; "
        "default: the top-left corner")


class Wavemaker(_Table):
    """A piston on the left wall (x = X(t)); the mesh stretches between it and the far wall.
    ``kind = "flap"``: a flap hinged ``hinge_depth`` m below the still water (default: on the
    bed), X(t) its excursion at the still-water line: the wall above the hinge height y_h is
    the line x = X(t) (y − y_h) / (y_s − y_h) (y_s the still-water level), the wall below it
    stays put. A flap makes regular, irregular, sinusoid and csv motions (with its own
    transfer function), not solitary waves.

    ``motion``: ``solitary`` (Goring 1978: dX/dt = c η/(d + η), with ``height`` H and the
    ``theory`` of the wave it follows), ``sinusoid`` (``amplitude``, ``period``, ``ramp``),
    ``regular`` (a wave of ``height`` H and ``period`` T: the stroke from Biesel's transfer
    function), ``irregular`` (a JONSWAP sea: ``hs``, ``tp``, ``gamma``, ``duration``, ``seed``) or
    ``csv`` (a user's ``file`` of t, X rows).
    """

    kind: Literal["piston", "flap"] = Field("piston",
            description="paddle type: 'piston' (the whole left wall moves) or 'flap' (the wall"
                        " turns about a hinge hinge_depth below the still water)")
    hinge_depth: float | None = Field(None, gt=0, description="flap: depth of the hinge below "
                                      "the still water (m); default: the water depth (hinged "
                                      "on the bed)")
    active_absorption: bool = Field(False, description="correct the paddle's velocity from "
                                    "the elevation measured at it, U = U_T − √(g/d)(η_p − η_T), "
                                    "so waves coming back are absorbed (regular or irregular "
                                    "motion)")
    absorption_drift_time: float | None = Field(None, ge=0, description="active absorption: "
            "time (s) over which the paddle ignores a steady level offset (the set-down of the "
            "waves it makes, water an outflow takes) and returns to its planned path; default "
            "ten wave periods; 0: no drift control (the paddle may creep forward)")
    absorption_zero_time: float | None = Field(None, ge=0, description="active absorption: "
            "time (s) from the start over which the paddle's gauge is zeroed (its reading of "
            "the tank at rest taken as zero) before the feedback starts; default one wave "
            "period, shorter than anything takes to come back from the far end")
    second_order: bool = Field(False, description="regular piston waves: add Madsen's (1971) "
                               "second-order stroke correction (no spurious free second "
                               "harmonic)")
    zone_length: float | None = Field(None, gt=0, description="length (m) of the zone in front "
                                      "of the piston whose mesh moves with it (the rest stays "
                                      "put); its bed must be flat; default: the whole flume")
    motion: Literal["solitary", "sinusoid", "regular", "irregular", "csv"] = Field(
            description="paddle motion: 'solitary' (Goring's method for one solitary wave), "
                        "'sinusoid' (X = A sin 2πt/T), 'regular' (a wave of height H and "
                        "period T by linear wavemaker theory), 'irregular' (a JONSWAP sea) or "
                        "'csv' (a recorded stroke X(t) from file)")
    height: float | None = Field(None, gt=0, description="solitary or regular wave height H (m)")
    theory: Literal["first_order", "grimshaw"] = Field("first_order",
            description="solitary: the wave the paddle makes: 'first_order' or 'grimshaw' "
                        "(third order, better for H/d ≳ 0.3)")
    amplitude: float | None = Field(None, gt=0, description="sinusoid stroke amplitude (m)")
    period: float | None = Field(None, gt=0, description="sinusoid or regular wave period (s)")
    ramp: float = Field(0.0, ge=0, description="sinusoid, regular or irregular ramp-up time (s)")
    hs: float | None = Field(None, gt=0, description="irregular: significant wave height (m)")
    tp: float | None = Field(None, gt=0, description="irregular: peak period (s)")
    gamma: float = Field(3.3, ge=1.0, le=20.0, description="irregular: JONSWAP peak "
                         "enhancement (1: Pierson–Moskowitz)")
    duration: float | None = Field(None, gt=0, description="irregular: the signal repeats "
                                   "after this (s); sets the frequency step 1/duration; "
                                   "default: the run's length")
    seed: int = Field(1, ge=0, description="irregular: random phases")
    file: str | None = Field(None, description="CSV of t, X (s, m) for motion = 'csv'")

    @model_validator(mode="after")
    def _needs(self) -> "Wavemaker":
        need = {"solitary": ["height"], "sinusoid": ["amplitude", "period"], "csv": ["file"],
                "regular": ["height", "period"], "irregular": ["hs", "tp"]}
        for key in need[self.motion]:
            if getattr(self, key) is None:
                what = type(self).model_fields[key].description
                raise ValueError(f"wavemaker.motion = '{self.motion}' needs wavemaker.{key}: "
                                 f"add it to [wavemaker] ({what})")
        if self.kind == "flap" and self.motion == "solitary":
            raise ValueError("wavemaker.kind = 'flap' cannot make a solitary wave: Goring's law "
                             "moves the whole depth at once; use kind = 'piston'")
        if self.kind != "flap" and self.hinge_depth is not None:
            raise ValueError(f"wavemaker.hinge_depth = {self.hinge_depth} is for a flap: set "
                             "wavemaker.kind = 'flap' or remove hinge_depth")
        if self.active_absorption and self.motion not in ("regular", "irregular"):
            raise ValueError("wavemaker.active_absorption = true needs motion = 'regular' or "
                             f"'irregular' (got '{self.motion}'): the elevation the paddle "
                             "should make comes from their wave components")
        for k in ("absorption_drift_time", "absorption_zero_time"):
            if getattr(self, k) is not None and not self.active_absorption:
                raise ValueError(f"wavemaker.{k} = {getattr(self, k)} tunes the active "
                                 "absorption: set wavemaker.active_absorption = true or remove "
                                 f"{k}")
        if self.second_order and (self.motion != "regular" or self.kind != "piston"):
            raise ValueError("wavemaker.second_order = true needs motion = 'regular' and kind = "
                             f"'piston' (got motion = '{self.motion}', kind = '{self.kind}'): "
                             "the correction is Madsen's for a regular wave from a piston")
        return self


class Absorption(_Table):
    """A damping zone at the far wall: over the last ``length`` m the velocity is relaxed
    towards rest, ∂u/∂t = … − σ(x) u with σ = σ_max ((x − x_0)/length)² (implicit in u*), so
    waves die out instead of reflecting. ``strength`` σ_max (1/s); default 2.5 ω with a regular
    or irregular wavemaker (ω = 2π/T or 2π/T_p: a linear long-wave model of the zone reflects
    0.1% of a wave over 1.5 wavelengths, 1.8% over one), else 10 √(g d) / length (see
    ``wavetank.build.default_damping_strength``). Make the zone a wavelength or longer."""

    length: float = Field(0.0, ge=0, description="damping zone length at the far wall (m); 0: off")
    strength: float | None = Field(None, gt=0,
            description="σ_max (1/s), the damping rate at the far wall; default 2.5 ω with a "
                        "regular or irregular wavemaker, else 10 √(g d) / length")


class Bed(_Table):
    """Bathymetry: the bed z_b(x) as a polyline from x = 0 to x = domain.length (slopes, bars,
    steps, plateaus), given as ``points = [[x, z], ...]`` or as ``file = "bed.csv"`` (rows
    ``x, z``; a header line and ``#`` comments are skipped; a relative path is read from the
    case file's folder, else the working directory). x must increase strictly along the bed (a
    profile that turns back crosses itself; make a step two points a little apart). Without a
    ``[bed]`` table the bed is flat at y = 0.

    With a bed, ``initial.depth`` is the still-water LEVEL, measured from y = 0 (the domain's
    floor), not a depth: the still-water depth at x is initial.depth − z_b(x). The bed must stay
    under the still water at the paddle (z(0) < initial.depth); further on it may rise above it
    (a beach: dry, air above it, and ``probes.runup`` measures the run-up on it). A bed that
    is not flat at z = 0 needs
    ``mesh.kind = "gmsh"`` (or a ``file`` mesh that follows it); with a wavemaker the piston's
    moving zone (``wavemaker.zone_length``) must lie over a flat stretch of bed.
    """

    points: list[list[float]] | None = Field(None,
            description="[[x, z], ...] the bed as a polyline from x = 0 to domain.length (m), "
                        "x strictly increasing")
    file: str | None = Field(None, min_length=1, description="CSV of x, z rows (m)")
    _xz = PrivateAttr(default=None)

    @model_validator(mode="after")
    def _read(self) -> "Bed":
        if (self.points is None) == (self.file is None):
            both = "both are given" if self.points is not None else "neither is given"
            raise ValueError(f"[bed] needs one of bed.points = [[x, z], ...] or bed.file = "
                             f"\"bed.csv\" ({both}); give exactly one, or drop [bed] for a "
                             "flat bed at y = 0")
        if self.file is not None:
            xz = _read_bed_csv(self.file)
            name = f"bed.file = '{self.file}' row"
        else:
            for i, pt in enumerate(self.points):
                if len(pt) != 2:
                    raise ValueError(f"bed.points[{i}] = {pt} is not an [x, z] pair; write "
                                     "each point as [x, z] in m")
            xz = np.array(self.points, dtype=float).reshape(-1, 2)
            name = "bed.points"
        if xz.shape[0] < 2:
            raise ValueError(f"{name.split(' row')[0]} has {xz.shape[0]} point(s): a bed "
                             "needs at least 2, from [0, z0] to [domain.length, z1]")
        for i in range(1, xz.shape[0]):
            if not xz[i, 0] > xz[i - 1, 0]:
                raise ValueError(f"{name}[{i}] = {xz[i].tolist()}: x does not increase (the "
                                 f"point before has x = {xz[i - 1, 0]:g}); list the bed from "
                                 "x = 0 to domain.length with x increasing: a bed that turns "
                                 "back crosses itself (make a step two points a little apart)")
        self._xz = xz
        return self

    @property
    def xz(self):
        """(n, 2) array of the points."""
        return self._xz

    def profile(self):
        """The bed as a :class:`wavetank.mesh.bed.BedProfile`."""
        from ..mesh.bed import BedProfile

        return BedProfile(self._xz[:, 0], self._xz[:, 1])


def _read_bed_csv(path: str):
    """(n, 2) x, z rows of a CSV file; a non-numeric first row is a header."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError as err:
        raise ValueError(f"bed.file = '{path}' cannot be read ({err.strerror or err}); check "
                         "the path (a relative path is read from the case file's folder, then "
                         "the working directory)") from None
    except UnicodeDecodeError:
        raise ValueError(f"bed.file = '{path}' is not a text file; give a CSV of x, z rows") \
            from None
    rows, seen = [], False
    for k, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        first, seen = not seen, True
        parts = [t.strip() for t in text.replace(";", ",").replace("\t", ",").split(",")
                 if t.strip()]
        if len(parts) == 1 and " " in parts[0]:
            parts = parts[0].split()
        try:
            vals = [float(t) for t in parts]
        except ValueError:
            if first:
                continue                                # a header line
            raise ValueError(f"bed.file = '{path}' line {k}: {line.strip()!r} is not two "
                             "numbers x, z") from None
        if len(vals) != 2 or not all(math.isfinite(v) for v in vals):
            raise ValueError(f"bed.file = '{path}' line {k}: {line.strip()!r} is not two "
                             "finite numbers x, z")
        rows.append(vals)
    return np.array(rows, dtype=float).reshape(-1, 2)


class Reseed(_Table):
    """Keep every cell between ``min_per_cell`` and ``max_per_cell`` particles by adding or
    removing *air* particles (water is never created or destroyed; every change is counted)."""

    enabled: bool = Field(True,
            description="re-seed air particles in top cells that run short (an open top loses "
                        "air through it)")
    min_per_cell: int = Field(4, ge=0,
            description="an air cell away from the water with fewer particles than this "
                        "gets new air particles; lowered to the fewest the seeding put in any "
                        "cell, so a freshly seeded tank is not re-seeded at once")
    max_per_cell: int = Field(200, ge=1,
            description="a top cell with more particles than this loses air particles")
    seed: int = Field(12345, ge=0,
            description="seed of the random generator that places re-seeded particles (runs "
                        "are reproducible)")

    @model_validator(mode="after")
    def _order(self) -> "Reseed":
        if self.max_per_cell <= self.min_per_cell:
            raise ValueError(f"reseed.max_per_cell = {self.max_per_cell} must exceed "
                             f"reseed.min_per_cell = {self.min_per_cell}; raise max_per_cell "
                             "or lower min_per_cell")
        return self


class Time(_Table):
    """Time stepping. ``step = "adaptive"`` (the default) picks each Δt by the rule in
    ``wavetank.timestep`` (particle Courant number ``cfl`` and the free-surface gravity-wave bound
    ``gravity_cfl``, growth at most ``max_growth`` per step, landing exactly on output times);
    ``dt`` is then the first step. ``step = "fixed"`` keeps Δt = ``dt`` throughout (the paper's
    cases)."""

    step: Literal["adaptive", "fixed"] = Field("adaptive",
            description="'adaptive' (Δt from the particle Courant number and the free-surface "
                        "bound, landing on every output time) or 'fixed' (time.dt throughout; "
                        "the paper's cases)")
    dt: float | None = Field(None, gt=0, le=10.0, description="fixed Δt, or the first adaptive Δt (s)")
    end: float = Field(gt=0,
            description="simulated time at which the run stops (s)")
    start: float = Field(0.0, ge=0,
            description="simulated time at which the run starts (s); the outputs' clock starts"
                        " here")
    cfl: float = Field(0.5, gt=0, le=2.0, description="target particle Courant number |u|Δt/h")
    gravity_cfl: float | None = Field(None, gt=0, le=2.0,
                                      description="Δt ≤ gravity_cfl · √(h_min / g): stable "
                                      "below 1.13; default 0.063 with the free or water-weighted "
                                      "particle shift, 0.025 with none or the tangential one "
                                      "(wavetank.timestep.default_gravity_cfl)")
    dt_max: float | None = Field(None, gt=0, description="largest adaptive Δt (s); default: none")
    dt_min: float = Field(1e-6, gt=0, description="an adaptive Δt below this stops the run")
    max_growth: float = Field(1.2, gt=1.0, le=10.0,
                              description="an adaptive Δt grows at most by this factor per step")

    @model_validator(mode="after")
    def _needs_dt(self) -> "Time":
        if self.step == "fixed" and self.dt is None:
            raise ValueError("time.step = 'fixed' needs time.dt (s)")
        if self.dt_max is not None and self.dt_max < self.dt_min:
            raise ValueError(f"time.dt_max = {self.dt_max} is below time.dt_min = {self.dt_min}")
        if self.dt is not None and self.dt < self.dt_min:
            raise ValueError(f"time.dt = {self.dt!r} s is below time.dt_min = {self.dt_min:g} s "
                             "(the shortest step a run takes); use a longer time.dt")
        if self.dt is not None and (self.end - self.start) / self.dt > MAX_STEPS:
            raise ValueError(f"time.dt = {self.dt!r} s takes {(self.end - self.start) / self.dt:.3g}"
                             f" steps from time.start to time.end, more than {MAX_STEPS:.0e}; "
                             "use a longer time.dt or a shorter run")
        return self


class Guard(_Table):
    """The blow-up guard: checks every ``check_every`` steps; any failed check stops the run with
    the step, time, cause and place, keeping the last checkpoint."""

    check_every: int = Field(10, ge=1, description="steps between checks")
    max_courant: float = Field(4.0, gt=0, description="particle Courant number |u|Δt/h that stops "
                               "the run")
    max_speed: float | None = Field(None, gt=0, description="particle speed (m/s) that stops the "
                                    "run; default 10 √(g · domain.height)")
    max_energy_growth: float = Field(2.0, gt=1.0, description="closed tank (no wavemaker): stop "
                                     "when the water's energy exceeds this × its initial energy")
    max_water_lost: float = Field(0.01, gt=0, le=1.0,
            description="open top: stop the run when this fraction of the water's particles "
                        "has left through it (a blown-up surface)")


class Checkpoint(_Table):
    """Full-state checkpoints in ``<out>/checkpoints/``; ``wavetank run --restart <out>``
    continues from the newest one."""

    interval: float | None = Field(None, ge=0, description="simulated seconds between "
                                   "checkpoints; default: a tenth of the run; 0: off")
    wall_interval: float = Field(900.0, ge=0, description="wall-clock seconds between checkpoints "
                                 "(whichever comes first); 0: off")
    keep: int = Field(2, ge=1, description="checkpoints kept (older ones are deleted)")


class Gauges(_Table):
    """Free-surface gauges: η measured from the particles in a strip around each x."""

    x: list[float] = Field(default_factory=list,
            description="x positions (m) of the free-surface gauges; each writes a column "
                        "eta_x<x> of gauges.csv")
    width: float | None = Field(None, gt=0, description="half-width of the gauge's hat kernel (m); "
                                "default 4 Δx_p")
    method: Literal["fraction", "count"] = Field(
        "fraction", description="'fraction': the column's water fraction (water over all "
        "particles) integrated up the strip, blind to the particles crowding; 'count': the "
        "water particles' area in the strip (reads crowding as elevation). The profiles use "
        "the same method")
    fraction_spacing: float | None = Field(None, gt=0, description="spacing of the "
                                           "water-fraction gauge's nodes up the strip (m); "
                                           "default Δx_p")
    array: list[float] = Field(default_factory=list, description="gauges (a subset of x, at "
                               "least 2) whose records are split into incident and reflected "
                               "waves (regular and irregular waves)")
    reflection_array: bool = Field(False, description="place gauges.array and near_array "
                                   "for a wave train (a near array one wavelength from the "
                                   "paddle, a far one before the damping zone, each at 0, 0.1 "
                                   "and 0.25 λ) and add them to gauges.x")
    near_array: list[float] = Field(default_factory=list, description="a second array (a "
                                    "subset of x, at least 2), near the paddle: the incident "
                                    "height there and at `array`, over the same settled "
                                    "window, gives the height change along the flume free of "
                                    "the reflected wave")

    @model_validator(mode="after")
    def _array_in_x(self) -> "Gauges":
        for name in ("array", "near_array"):
            arr = getattr(self, name)
            missing = [a for a in arr if not any(abs(a - x) < 1e-9 for x in self.x)]
            if missing:
                raise ValueError(f"gauges.{name} = {arr}: {missing} are not in gauges.x; "
                                 "add them to gauges.x")
            if len(arr) == 1:
                raise ValueError(f"gauges.{name} needs at least two gauges (or none)")
            xs = sorted(arr)
            close = [(a, b) for a, b in zip(xs, xs[1:]) if b - a < 1e-6]
            if close:
                raise ValueError(f"gauges.{name} = {arr}: the gauges at {close[0][0]:g} and "
                                 f"{close[0][1]:g} m coincide; the incident/reflected split "
                                 "needs gauges at distinct positions (a tenth to a third of a "
                                 "wavelength apart)")
        if self.near_array and not self.array:
            raise ValueError("gauges.near_array is compared with gauges.array: set gauges.array "
                             "too (an array near the far end)")
        return self


class Probes(_Table):
    """Point probes (pressure, velocity) at ``points`` [[x, y], ...], the force on the far
    wall and a run-up gauge on a beach, written to probes.csv at every output interval."""

    points: list[list[float]] = Field(default_factory=list,
            description="[[x, y], ...] points (m) where the pressure and the velocity are "
                        "written to probes.csv")
    wall_force: bool = Field(False, description="∫ p dy on the far wall (N per m width)")
    runup: bool = Field(False, description="run-up gauge on the beach: the shoreline's x and "
                        "its height above still water (needs a [bed] that rises above "
                        "initial.depth)")
    runup_layer: float | None = Field(None, gt=0, description="run-up gauge: the water within "
                                      "this height (m) of the bed counts as on the beach (a "
                                      "run-up wire's height above the slope); default 2 "
                                      "particle spacings")

    @model_validator(mode="after")
    def _layer_needs_gauge(self) -> "Probes":
        if self.runup_layer is not None and not self.runup:
            raise ValueError(f"probes.runup_layer = {self.runup_layer} is the run-up gauge's "
                             "layer: set probes.runup = true or remove it")
        return self


def _check_name(key: str, name: str, names: str) -> None:
    """Refuse a name that cannot stand in a boundary tag or a CSV column."""
    if not all(c.isalnum() or c in "_-." for c in name):
        raise ValueError(f"{key} = {name!r}: use letters, digits, '_', '-' or '.' "
                         f"(it names {names})")


class Structure(_Table):
    """A solid body fixed in the flume (a seawall, a caisson, a dike, a submerged breakwater, a
    deck): a closed polygon ``polygon = [[x, y], ...]`` (any orientation, not crossing itself)
    or the shorthand ``rectangle = [x0, y0, x1, y1]``. The mesh (``mesh.kind = "gmsh"``) leaves
    it out as a hole with free-slip walls, its edges refined to ``size``; particles never enter
    it. A body may stand on the bed (its part below the bed is ground), float clear of it by
    two cells or more (a deck), or pierce the surface. Its loads (force and moment from the
    pressure on its faces) go to loads.csv, their peaks to summary.json."""

    name: str = Field(min_length=1, max_length=64,
            description="the body's name: its boundary in the mesh is body:<name>, its columns "
                        "in loads.csv start with it")
    polygon: list[list[float]] | None = Field(None,
            description="[[x, y], ...] the body's outline (m), three or more vertices, either "
                        "orientation, the last joined to the first")
    rectangle: list[float] | None = Field(None, min_length=4, max_length=4,
            description="[x0, y0, x1, y1] (m): the rectangle [x0, x1] × [y0, y1] instead of a "
                        "polygon")
    size: float | None = Field(None, gt=0,
            description="cell size (m) along the body's edges, within three cells of them; "
                        "default mesh.size_surface, else mesh.size")
    moment_about: list[float] | None = Field(None, min_length=2, max_length=2,
            description="[x, y] (m) of the point the moment is taken about (positive "
                        "counter-clockwise); default the polygon's centroid")
    probes: list[list[float]] = Field(default_factory=list,
            description="[[x, y], ...] pressure probes on the body's face (m): each moves to "
                        "the nearest point of the outline (it must lie within two cells of it)"
                        " and its pressure goes to loads.csv")

    @model_validator(mode="after")
    def _outline(self) -> "Structure":
        from ..mesh.bodies import self_intersection, signed_area

        n = self.name
        _check_name("structures.name", n, "the body's boundary and its loads.csv columns")
        if (self.polygon is None) == (self.rectangle is None):
            both = "both are given" if self.polygon is not None else "neither is given"
            raise ValueError(f"structure '{n}' needs one of polygon = [[x, y], ...] or "
                             f"rectangle = [x0, y0, x1, y1] ({both}); give exactly one")
        if self.rectangle is not None:
            x0, y0, x1, y1 = self.rectangle
            if not (x1 > x0 and y1 > y0):
                raise ValueError(f"structure '{n}': rectangle = {self.rectangle} needs x0 < x1 "
                                 "and y0 < y1 (write it as [x0, y0, x1, y1], the lower left "
                                 "corner first)")
        else:
            for i, pt in enumerate(self.polygon):
                if len(pt) != 2:
                    raise ValueError(f"structure '{n}': polygon[{i}] = {pt} is not an [x, y] "
                                     "pair; write each vertex as [x, y] in m")
            v = self.vertices
            if v.shape[0] < 3:
                raise ValueError(f"structure '{n}': polygon has {v.shape[0]} distinct "
                                 "vertices; a body needs three or more")
            bad = self_intersection(v)
            if bad is not None:
                i, j = bad
                raise ValueError(f"structure '{n}': polygon crosses itself (edges {i} and {j}, "
                                 f"from {v[i].tolist()} and {v[j].tolist()}); list the "
                                 "vertices in order around the outline")
            if abs(signed_area(v)) <= 1e-12 * float(np.ptp(v, axis=0).max()) ** 2:
                raise ValueError(f"structure '{n}': polygon has no area (its vertices are on "
                                 "one line); give the outline of a solid")
        for i, pt in enumerate(self.probes):
            if len(pt) != 2:
                raise ValueError(f"structure '{n}': probes[{i}] = {pt} is not an [x, y] pair")
        return self

    @property
    def vertices(self) -> np.ndarray:
        """(n, 2) the outline as given (a rectangle counter-clockwise from (x0, y0)), without a
        repeated closing vertex."""
        from ..mesh.bodies import rectangle

        if self.rectangle is not None:
            return rectangle(*self.rectangle)
        v = np.array(self.polygon, dtype=float).reshape(-1, 2)
        if v.shape[0] > 1 and np.allclose(v[0], v[-1]):
            v = v[:-1]
        return v

    def body(self):
        """The body as a :class:`wavetank.mesh.bodies.Body` (counter-clockwise)."""
        from ..mesh.bodies import Body

        return Body.of(self.name, self.vertices)


class Loads(_Table):
    """When loads.csv is written: each structure's force (Fx, Fy) and moment, and its face
    probes' pressures. Impact peaks last milliseconds: ``interval = 0`` writes every step."""

    interval: float | None = Field(None, ge=0,
            description="seconds between rows of loads.csv; 0: every step; default "
                        "output.interval")


class Overtopping(_Table):
    """Water over the structures: the volume per metre width that has crossed each crest line
    landward (in +x), cumulative and per wave, in overtopping.csv; the mean discharge q
    (m³/s per m) in summary.json. A crest line is the vertical line at x from y_crest up;
    below y_crest a body (or the bed) must close the line, so water reaches the far side only
    over the crest. The volume is the water landward of the line, plus what left the flume
    there or an outflow took, less what was there at the start: a basin behind the structure
    keeps what comes over (size it to hold it), or an outflow ([[outflows]]) takes it out."""

    crests: list[str] = Field(default_factory=list,
            description="names of structures whose top is a crest line (at the highest vertex;"
                        " the landward one of several)")
    lines: list[list[float]] = Field(default_factory=list,
            description="[[x, y_crest], ...] crest lines (m) given by position and height")
    wave_period: float | None = Field(None, gt=0,
            description="per-wave volumes: windows of this many seconds from "
                        "overtopping.from_time; default wavemaker.period (regular) or "
                        "wavemaker.tp (irregular), else one window (a solitary wave)")
    from_time: float = Field(0.0, ge=0,
            description="start (s) of the mean discharge's averaging (the first wave's "
                        "arrival) and of the per-wave windows")
    interval: float | None = Field(None, ge=0,
            description="seconds between rows of overtopping.csv; 0: every step; default "
                        "output.interval")

    @model_validator(mode="after")
    def _some(self) -> "Overtopping":
        if not self.crests and not self.lines:
            raise ValueError("[overtopping] has no crest: give overtopping.crests = "
                             "[\"<structure name>\"] or overtopping.lines = [[x, y_crest]], or "
                             "drop the table")
        for i, pt in enumerate(self.lines):
            if len(pt) != 2:
                raise ValueError(f"overtopping.lines[{i}] = {pt} is not an [x, y_crest] pair")
        return self


class Outflow(_Table):
    """A sink that takes water out of the flume and counts it: after every step each water
    particle inside ``box`` becomes an air particle at rest (the mesh stays filled, so the
    pressure problem is unchanged), and the water taken, particles × their area, goes to
    overtopping.csv and summary.json. Put one behind a structure so overtopped water leaves
    instead of running back over the crest."""

    name: str = Field("outflow", min_length=1, max_length=64,
            description="the sink's name: its column in overtopping.csv is outflow_<name>_m3_"
                        "per_m, its figures in summary.json go under it")
    box: list[float] = Field(min_length=4, max_length=4,
            description="[x0, y0, x1, y1] (m): the rectangle [x0, x1] × [y0, y1] whose water "
                        "is taken out; it may reach into the bed, not into a structure, the "
                        "initial water or (with [overtopping]) seaward of a crest line")

    @model_validator(mode="after")
    def _box(self) -> "Outflow":
        n = self.name
        _check_name("outflows.name", n, "the outflow's column in overtopping.csv")
        x0, y0, x1, y1 = self.box
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"outflow '{n}': box = {self.box} needs x0 < x1 and y0 < y1 "
                             "(write it as [x0, y0, x1, y1], the lower left corner first)")
        return self


class Output(_Table):
    interval: float = Field(0.05, gt=0, description="energy, volume and gauge sampling (s)")
    fields_interval: float = Field(1.0, ge=0, description="mesh snapshots (s); 0: off")
    particles_interval: float = Field(5.0, ge=0, description="particle snapshots (s); 0: off")
    particle_stride: int = Field(1, ge=1, description="write every n-th particle")
    profile_times: list[float] = Field(default_factory=list,
                                       description="times (s) of free-surface profiles η(x)")
    profile_spacing: float | None = Field(None, gt=0, description="profile sampling (m); "
                                          "default: 2 Δx_p")
    plots: bool = Field(True,
            description="write gauges.png and energy.png at the end (and "
                        "height_along_flume.png, spectrum.png for wave trains)")
    progress: bool = Field(True,
            description="show a progress bar on the terminal (--no-progress turns it off)")


class Run(_Table):
    threads: int | None = Field(None, ge=1, description="numba threads; default: all cores")
    name: str = Field("run",
            description="the run's name: its default output folder is runs/<name>")

    @model_validator(mode="after")
    def _plain_name(self) -> "Run":
        n = self.name
        if not n.strip() or n.strip() in (".", "..") or any(c in n for c in "/\\\0"):
            raise ValueError(f"run.name = {n!r}: the default output folder is runs/<run.name>, "
                             "so the name must be a plain folder name (not empty, no '/', '\\' "
                             "or '..'); e.g. run.name = \"my_run\"")
        return self


class Resolution(_Table):
    """The mesh, the particles and a wave train's step from the case's waves at one accuracy
    level (``wavetank.case.derive``; the rule and its measurements: Presets and resolution).
    Keys the case sets (mesh.nx, particles.spacing, ...) win."""

    level: float | Literal["draft", "standard", "fine"] = Field("standard",
            description="accuracy level f: 40 f cells per shortest wavelength, 1.2 f mesh "
                        "rows and 4 f particle rows per wave height, at least 4 f particles "
                        "per triangle, a wave train's fixed "
                        "step T / (133 f) of the shortest wave's period (T / (533 f) with "
                        "the tangential shift or an absorbing paddle; at most "
                        "0.063 √(h_min / g) for a shallow, steep train, H λ² / d³ > 8); "
                        "'draft' = 1, "
                        "'standard' = 1.5 (the shipped wave trains' rule), 'fine' = 2")

    @model_validator(mode="after")
    def _range(self) -> "Resolution":
        if not isinstance(self.level, str) and not (0.25 <= self.level <= 8.0):
            raise ValueError(f"resolution.level = {self.level!r} is outside 0.25 to 8; use a "
                             "number in that range or 'draft' (1), 'standard' (1.5), 'fine' (2)")
        return self


class Case(_Table):
    numerics: Literal["wavetank", "paper"] | None = Field(None,
            description="a named set of the numerical settings, each filled in where the case"
                        " leaves it out: 'paper' (the printed method: PIC/FLIP, Eq. 5 and Eq. "
                        "12 as printed, no shift, Δt = 1 ms fixed) or 'wavetank' (adjoint "
                        "XPIC, ρ-weighted Eq. 12, shifting; the diagonal, the shift, the step,"
                        " the damping zone and the ramp chosen from the waves); none: the "
                        "schema's defaults")
    resolution: Resolution | None = None
    domain: Domain
    mesh: Mesh
    fluid: Fluid = Fluid()
    initial: Initial
    particles: Particles
    transfer: Transfer = Transfer()
    solver: Solver = Solver()
    boundaries: Boundaries = Boundaries()
    wavemaker: Wavemaker | None = None
    bed: Bed | None = None
    absorption: Absorption = Absorption()
    reseed: Reseed = Reseed()
    time: Time
    gauges: Gauges = Gauges()
    probes: Probes = Probes()
    structures: list[Structure] = Field(default_factory=list,
            description="solid bodies fixed in the flume ([[structures]] tables)")
    loads: Loads = Loads()
    overtopping: Overtopping | None = None
    outflows: list[Outflow] = Field(default_factory=list,
            description="sinks that take water out of the flume and count it ([[outflows]] "
                        "tables)")
    output: Output = Output()
    guard: Guard = Guard()
    checkpoint: Checkpoint = Checkpoint()
    run: Run = Run()
    # filled by case_from_dict: the derived values (wavetank.case.derive.Derived) and warnings
    _derived: list = PrivateAttr(default_factory=list)
    _notes: list = PrivateAttr(default_factory=list)

    def __eq__(self, other) -> bool:
        """Cases are equal when their values are, wherever the values came from."""
        if not isinstance(other, Case):
            return NotImplemented
        return self.__dict__ == other.__dict__

    def __hash__(self) -> int:
        return hash(self.model_dump_json())

    @property
    def derived(self) -> list:
        """The values the program chose for this case, each with its reason."""
        return list(self._derived)

    @property
    def notes(self) -> list:
        """Warnings about settings that run but are unlikely to be accurate."""
        return list(self._notes)

    @model_validator(mode="after")
    def _check_geometry(self) -> "Case":
        L, H = self.domain.length, self.domain.height
        ini = self.initial
        self._check_water_bodies()
        if ini.depth is None:
            needs = [(self.wavemaker is not None, "a [wavemaker] (its wave theory)"),
                     (self.probes.runup, "probes.runup (the still-water line on the beach)"),
                     (self.mesh.size_surface is not None,
                      "mesh.size_surface (the band about the still-water line)")]
            for need, what in needs:
                if need:
                    raise ValueError(f"{what} needs initial.depth, the still-water depth; give"
                                     " initial.depth (the [[initial.water]] bodies may stand "
                                     "on top of it)")
        elif ini.depth >= H:
            raise ValueError(f"initial.depth = {ini.depth} is not below the top of the domain "
                             f"(domain.height = {H}); lower the depth or raise the domain")
        top_of_surface = ini.level + (ini.amplitude if ini.surface == "cosine" else 0.0)
        bottom_of_surface = ini.level - (ini.amplitude if ini.surface == "cosine" else 0.0)
        if top_of_surface >= H:
            raise ValueError(f"initial.amplitude = {ini.amplitude}: the surface crest at "
                             f"{top_of_surface:g} m (initial.depth + amplitude) is above the "
                             f"domain top (domain.height = {H} m); "
                             "use a smaller amplitude or a taller domain")
        if ini.depth is not None and bottom_of_surface <= 0.0:
            raise ValueError(f"initial.amplitude = {ini.amplitude}: the trough at "
                             f"{bottom_of_surface:g} m reaches the bed; use amplitude < depth "
                             f"(initial.depth = {ini.depth})")
        if self.mesh.kind == "structured":     # a mesh file is checked once read (build_mesh)
            dx, dy = L / self.mesh.nx, H / self.mesh.ny
            if self.mesh.size_surface is not None:
                if self.mesh.size_surface > dy:
                    raise ValueError(f"mesh.size_surface = {self.mesh.size_surface} is coarser "
                                     f"than the rows elsewhere (domain.height / mesh.ny = "
                                     f"{dy:g} m); the band at the surface is meant to be finer: "
                                     f"use size_surface ≤ {dy:g} or a smaller mesh.ny")
                dy = self.mesh.size_surface
            if self.particles.spacing > min(dx, dy):
                raise ValueError(f"particles.spacing = {self.particles.spacing} is coarser than "
                                 f"the cells ({dx:g} × {dy:g} m: domain.length / mesh.nx × "
                                 f"domain.height / mesh.ny{', mesh.size_surface' if self.mesh.size_surface is not None else ''}); "
                                 f"use spacing ≤ {min(dx, dy):g} so every cell starts with "
                                 "particles")
            tri = dx * dy / (4.0 if self.mesh.diagonal == "crossed" else 2.0)
            per = tri / self.particles.spacing ** 2
            if per < 1.0:
                raise ValueError(f"particles.spacing = {self.particles.spacing:g} seeds "
                                 f"{per:.2g} particles per triangle ({dx:g} × {dy:g} m cells):"
                                 " some triangles start empty and the waves lose their energy "
                                 "(the standing wave lost 52% in 4 periods at 0.5 per "
                                 "triangle); use particles.spacing ≤ "
                                 f"{math.sqrt(tri / 4.0):.4g} for 4 per triangle, or fewer "
                                 "cells, or [resolution] to choose both")
        for i, xg in enumerate(self.gauges.x):
            if not (0.0 <= xg <= L):
                raise ValueError(f"gauges.x[{i}] = {xg} lies outside the flume [0, {L}]; "
                                 "move the gauge inside or lengthen domain.length")
        if self.boundaries.pressure_reference is not None:
            px, py = self.boundaries.pressure_reference
            if not (0.0 <= px <= L and 0.0 <= py <= H):
                raise ValueError(f"boundaries.pressure_reference = {[px, py]} lies outside the "
                                 f"domain [0, {L}] × [0, {H}]; pick a point inside")
        wm = self.wavemaker
        if wm is not None and wm.motion == "solitary" and wm.height is not None:
            from ..waves.solitary import MAX_RELATIVE_HEIGHT

            if wm.height > MAX_RELATIVE_HEIGHT * ini.depth:
                raise ValueError(f"wavemaker.height = {wm.height} is {wm.height / ini.depth:.3g} "
                                 f"× initial.depth = {ini.depth}: a solitary wave higher than "
                                 f"{MAX_RELATIVE_HEIGHT} d breaks and the paddle theories do not "
                                 f"apply; use wavemaker.height ≤ "
                                 f"{MAX_RELATIVE_HEIGHT * ini.depth:.4g}")
        for i, pt in enumerate(self.probes.points):
            if len(pt) != 2 or not (0.0 <= pt[0] <= L and 0.0 <= pt[1] <= H):
                raise ValueError(f"probes.points[{i}] = {pt} is not an [x, y] inside the "
                                 f"domain [0, {L}] × [0, {H}]")
        if self.absorption.length >= 0.5 * L:
            raise ValueError(f"absorption.length = {self.absorption.length} m takes half the "
                             f"flume or more (domain.length = {L} m); a damping zone of one or "
                             "two wavelengths is enough: shorten it")
        if self.wavemaker is not None and self.boundaries.top != "open":
            raise ValueError("a wavemaker pushes water into the flume: it needs "
                             "boundaries.top = 'open' (p = 0, air leaves through the top); "
                             f"got boundaries.top = '{self.boundaries.top}'")
        if self.time.start >= self.time.end:
            raise ValueError(f"time.end = {self.time.end} is not after time.start = "
                             f"{self.time.start}; set time.end > time.start")
        for i, tp in enumerate(self.output.profile_times):
            if not (self.time.start <= tp <= self.time.end):
                raise ValueError(f"output.profile_times[{i}] = {tp} is outside the run "
                                 f"[{self.time.start}, {self.time.end}] s; pick times between "
                                 "time.start and time.end")
        if self.time.dt is not None and self.time.dt > self.time.end - self.time.start:
            raise ValueError(f"time.dt = {self.time.dt} is longer than the run "
                             f"({self.time.end - self.time.start} s); use a smaller time.dt or "
                             "a later time.end")
        return self

    def _lattice_in(self, lo, hi) -> tuple[np.ndarray, bool]:
        """The seeding lattice's points (``particles.seeding.lattice_positions``) inside the
        box [lo, hi], every k-th along each axis where there would be more than
        LATTICE_CHECK_POINTS (the checks then run at that coarser sampling); and whether
        the points are the lattice's own."""
        L, H, sp = self.domain.length, self.domain.height, self.particles.spacing
        hx, hy = L / max(1, round(L / sp)), H / max(1, round(H / sp))
        n = ((hi[0] - lo[0]) / hx + 2) * ((hi[1] - lo[1]) / hy + 2)
        exact = n <= LATTICE_CHECK_POINTS
        if not exact:
            # a lattice too fine to list: sample the box on a coarser grid of its points
            f = math.sqrt(n / LATTICE_CHECK_POINTS)
            hx, hy = hx * math.ceil(f), hy * math.ceil(f)
        ix = np.arange(max(0, math.floor(lo[0] / hx - 0.5)),
                       min(round(L / hx), math.ceil(hi[0] / hx)))
        iy = np.arange(max(0, math.floor(lo[1] / hy - 0.5)),
                       min(round(H / hy), math.ceil(hi[1] / hy)))
        X, Y = np.meshgrid((ix + 0.5) * hx, (iy + 0.5) * hy, indexing="xy")
        return np.stack([X.ravel(), Y.ravel()], axis=1), exact

    def _check_water_bodies(self) -> None:
        """Each [[initial.water]] body inside the domain and above the bed, holding particles,
        adding water (not a still body under the still water) and not overlapping another."""
        L, H = self.domain.length, self.domain.height
        tol = 1e-9 * max(L, H)
        ini = self.initial
        bed = self.bed.profile() if self.bed is not None else None
        inside = []
        for i, w in enumerate(ini.water):
            xy = w.outline()
            key = f"initial.water[{i}]"
            lo, hi = xy.min(axis=0), xy.max(axis=0)
            if lo[0] < -tol or hi[0] > L + tol or lo[1] < -tol or hi[1] > H + tol:
                raise ValueError(f"{key} spans x from {lo[0]:g} to {hi[0]:g}, y from {lo[1]:g} "
                                 f"to {hi[1]:g} m and leaves the domain [0, {L:g}] × [0, {H:g}] "
                                 "(domain.length × domain.height); move or shrink it inside")
            pts, exact = self._lattice_in(lo, hi)
            if bed is not None and len(pts):
                pts = pts[pts[:, 1] > bed(pts[:, 0]) + 1e-9 * H]
            pts = pts[w.contains(pts)] if len(pts) else pts
            if not len(pts) and exact:
                where, under = ((" above the bed", " or lies under the bed") if bed is not None
                                else ("", ""))
                raise ValueError(f"{key} holds no particle{where}: it is smaller than the "
                                 f"particle lattice (particles.spacing = "
                                 f"{self.particles.spacing:g} m){under}; enlarge it or use a "
                                 "finer particles.spacing")
            if ini.depth is not None and not any(w.velocity) and len(pts):
                if bool(np.all(pts[:, 1] < ini.eta0(pts[:, 0], L))):
                    raise ValueError(f"{key} lies wholly under the still water (initial.depth = "
                                     f"{ini.depth:g} m) and is at rest: it adds no water; "
                                     "remove it, raise its top above the surface or give it "
                                     "a velocity")
            inside.append((lo, hi, w))
        for i, (lo_i, hi_i, wi) in enumerate(inside):
            for j in range(i + 1, len(inside)):
                lo_j, hi_j, wj = inside[j]
                lo, hi = np.maximum(lo_i, lo_j), np.minimum(hi_i, hi_j)
                if np.any(lo >= hi):
                    continue
                pts, _ = self._lattice_in(lo, hi)
                if len(pts) and bool(np.any(wi.contains(pts) & wj.contains(pts))):
                    raise ValueError(f"initial.water[{i}] and initial.water[{j}] overlap; a "
                                     "particle can belong to one body only: merge them into "
                                     "one polygon or move them apart")

    @model_validator(mode="after")
    def _check_bed_and_mesh(self) -> "Case":
        """The bed against the domain, the water and the mesh; the gmsh mesh's size; the
        piston's moving zone over a flat bed."""
        L, H = self.domain.length, self.domain.height
        d = self.initial.level
        dry = self.initial.depth is None          # water bodies only: no still water
        tol = 1e-9 * max(L, H)
        bed = self.bed
        if bed is not None:
            xz = bed.xz
            src = "bed.points" if bed.points is not None else f"bed.file = '{bed.file}' row"
            for i, (x, z) in enumerate(xz.tolist()):
                if not (-tol <= x <= L + tol):
                    raise ValueError(f"{src}[{i}] = [{x:g}, {z:g}] leaves the domain: x is "
                                     f"outside [0, domain.length = {L:g}]; keep the bed within "
                                     "the flume")
                if z < -tol:
                    raise ValueError(f"{src}[{i}] = [{x:g}, {z:g}] leaves the domain: z is "
                                     "below its floor y = 0; shift the bed up (z ≥ 0)")
                if z >= H:
                    raise ValueError(f"{src}[{i}] = [{x:g}, {z:g}] is at or above the top of "
                                     f"the domain (domain.height = {H:g}); lower the bed")
                if z >= d and x < tol and not dry:
                    raise ValueError(f"{src}[{i}] = [{x:g}, {z:g}]: the bed at the paddle (x = "
                                     f"0) lies above the still water (initial.depth = {d:g} is "
                                     "the still-water level from y = 0 when there is a bed); "
                                     f"keep z < {d:g} there or raise initial.depth")
            if abs(xz[0, 0]) > tol or abs(xz[-1, 0] - L) > tol:
                i, x = (0, xz[0, 0]) if abs(xz[0, 0]) > tol else (len(xz) - 1, xz[-1, 0])
                raise ValueError(f"{src}[{i}] has x = {x:g}: the bed must run from x = 0 (the "
                                 f"paddle's wall) to x = domain.length = {L:g} (the far wall); "
                                 "start and end it there")
            prof = bed.profile()
            if self.initial.surface == "cosine":
                xs = np.union1d(np.linspace(0.0, L, 2001), prof.x)
                wet = prof(xs) < d                        # a beach above the still water
                gap = np.where(wet, self.initial.eta0(xs, L) - prof(xs), np.inf)
                if gap.min() <= 0.0:
                    x = float(xs[int(np.argmin(gap))])
                    raise ValueError(f"initial.amplitude = {self.initial.amplitude}: the "
                                     f"surface's trough reaches the bed near x = {x:g} m; use a "
                                     "smaller amplitude or a lower bed")
            if self.mesh.kind == "structured" and not (prof.is_flat and prof.z[0] == 0.0):
                raise ValueError("a [bed] that is not flat at z = 0 needs a mesh that follows "
                                 "it: set mesh.kind = \"gmsh\" with mesh.size (or \"file\" "
                                 "with a mesh of the domain above the bed)")
        if self.probes.runup and (bed is None or float(bed.xz[:, 1].max()) < d):
            raise ValueError("probes.runup = true needs a beach: a [bed] that rises above the "
                             f"still water (initial.depth = {d:g}) before the far wall; add "
                             "one or set probes.runup = false")
        if self.mesh.kind != "structured" and self.mesh.diagonal == "switching":
            raise ValueError(f"mesh.diagonal = 'switching' takes turns between the structured "
                             f"mesh's two diagonals; mesh.kind = '{self.mesh.kind}' has its own "
                             "triangles: use mesh.kind = 'structured' or drop mesh.diagonal")
        if self.mesh.diagonal == "switching" and self.time.step == "fixed" \
                and self.wavemaker is not None:
            wm = self.wavemaker
            period = {"regular": getattr(wm, "period", None),
                      "irregular": getattr(wm, "tp", None)}.get(getattr(wm, "motion", None))
            steps = self.mesh.switch_steps or SWITCH_STEPS
            if period and steps * self.time.dt > period / 8.0 * (1.0 + 1e-4):
                raise ValueError(
                    f"mesh.switch_steps = {steps} with time.dt = "
                    f"{self.time.dt:g} s is a turn of {steps * self.time.dt:.4g}"
                    f" s, more than an eighth of the wave period (wavemaker."
                    f"{'period' if wm.motion == 'regular' else 'tp'} = {period:g} s): switches at a "
                    "fixed phase of the wave force its harmonics; use mesh.switch_steps ≤ "
                    f"{max(1, int(period / 8.0 / self.time.dt * (1.0 + 1e-4)))}")
        if self.mesh.kind == "structured" and self.mesh.diagonal == "crossed" \
                and self.mesh.nx is not None and self.mesh.ny is not None:
            dy = min(H / self.mesh.ny, self.mesh.size_surface or H)
            per_cell = (L / self.mesh.nx) * dy / 4.0 / self.particles.spacing ** 2
            if per_cell < CROSSED_MIN_PER_CELL:
                need = math.sqrt((L / self.mesh.nx) * dy / 4.0 / CROSSED_MIN_PER_CELL)
                raise ValueError(f"mesh.diagonal = 'crossed' with particles.spacing = "
                                 f"{self.particles.spacing:g} seeds {per_cell:.2g} particles "
                                 f"per triangle; the crossed mesh needs "
                                 f"{CROSSED_MIN_PER_CELL} or more (with 5.2 a standing wave's "
                                 "energy doubled within 2 periods): use particles.spacing ≤ "
                                 f"{need:.4g}, or fewer cells")
        if self.mesh.kind == "gmsh":
            h = self.mesh.size
            if h > 0.5 * min(L, H):
                raise ValueError(f"mesh.size = {h} is more than half the domain "
                                 f"({L:g} × {H:g} m); use a smaller cell size")
            area = L * H - (bed.profile().integral(0.0, L) if bed is not None else 0.0)
            hs = self.mesh.size_surface or h
            n_est = area / (0.433 * hs * hs)
            if n_est > 5e6:
                raise ValueError(f"mesh.size = {h} (mesh.size_surface = {hs}) would make about "
                                 f"{n_est:.2g} cells; use a larger size (at most about 5e6 "
                                 "cells)")
            if self.particles.spacing > hs:
                raise ValueError(f"particles.spacing = {self.particles.spacing} is coarser than "
                                 f"the cells (mesh.size{'_surface' if self.mesh.size_surface else ''}"
                                 f" = {hs}); use spacing ≤ {hs / 4:g} for about 16 or more "
                                 "particles per cell")
        wm = self.wavemaker
        if wm is not None:
            Lz = wm.zone_length
            if Lz is not None and Lz > L + tol:
                raise ValueError(f"wavemaker.zone_length = {Lz:g} is longer than the flume "
                                 f"(domain.length = {L:g}); use zone_length ≤ {L:g}, or leave "
                                 "it out to stretch the whole flume")
            if bed is not None:
                prof = bed.profile()
                z0 = float(prof.z[0])
                k = 0
                while k + 1 < prof.x.size and prof.z[k + 1] == z0:
                    k += 1
                flat_to = float(prof.x[k])          # the bed is flat on [0, flat_to]
                reach = L if Lz is None else Lz
                lo, hi = prof.range_on(0.0, reach)
                if hi - lo > tol:
                    if Lz is None:
                        raise ValueError("the piston's moving mesh stretches the whole flume "
                                         "(no wavemaker.zone_length), which would move the bed; "
                                         "set wavemaker.zone_length to at most "
                                         f"{flat_to:g} m (the bed is flat from x = 0 to there)")
                    raise ValueError(f"wavemaker.zone_length = {Lz:g} reaches over the bed's rise "
                                     f"(z from {lo:g} to {hi:g} m on [0, {Lz:g}]): the zone in "
                                     "front of the piston moves with it and its bed must be "
                                     f"flat; use zone_length ≤ {flat_to:g}")
                if wm.motion == "solitary" and wm.height is not None and z0 > 0.0:
                    from ..waves.solitary import MAX_RELATIVE_HEIGHT

                    dp = d - z0
                    if wm.height > MAX_RELATIVE_HEIGHT * dp:
                        raise ValueError(f"wavemaker.height = {wm.height} is "
                                         f"{wm.height / dp:.3g} × the still-water depth at the "
                                         f"paddle ({dp:g} m = initial.depth − bed z at x = 0); "
                                         f"use wavemaker.height ≤ {MAX_RELATIVE_HEIGHT * dp:.4g}")
        return self

    @model_validator(mode="after")
    def _check_structures(self) -> "Case":
        """Bodies the mesh can be made around: inside the flume and clear of its walls, apart
        from each other, standing on the bed or clear of it, at least two cells thick, out of
        the paddle's moving zone; probes on their faces, crest lines closed below."""
        from ..mesh import bodies as geo

        sts = self.structures
        ov = self.overtopping
        if not sts:
            if ov is not None and ov.crests:
                raise ValueError(f"overtopping.crests = {ov.crests} names structures, but the "
                                 "case has no [[structures]]; add them or use overtopping.lines")
            return self
        if self.mesh.kind != "gmsh":
            raise ValueError(f"[[structures]] need a mesh that leaves them out: set mesh.kind "
                             f"= \"gmsh\" with mesh.size (mesh.kind = '{self.mesh.kind}' cannot "
                             "cut holes)")
        if self.solver.balance != "none":
            raise ValueError(f"solver.balance = '{self.solver.balance}' integrates the density "
                             "up columns of the whole flume, through the bodies of "
                             "[[structures]]; use solver.balance = 'none' with structures")
        L, H = self.domain.length, self.domain.height
        names = [st.name for st in sts]
        for n in names:
            if names.count(n) > 1:
                raise ValueError(f"two structures are named '{n}': give each its own name")
        prof = self.bed.profile() if self.bed is not None else None
        bed_line = (np.stack([prof.x, prof.z], axis=1) if prof is not None
                    else np.array([[0.0, 0.0], [L, 0.0]]))
        base = self.mesh.size_surface or self.mesh.size
        bodies = [st.body() for st in sts]
        cells = [st.size or base for st in sts]
        for st, b, h in zip(sts, bodies, cells):
            v, n = b.vertices, st.name
            lo, hi = v.min(axis=0), v.max(axis=0)
            clear = 2.0 * h
            if lo[0] < clear or hi[0] > L - clear or hi[1] > H - clear:
                side = ("the paddle's wall x = 0" if lo[0] < clear else
                        f"the far wall x = {L:g}" if hi[0] > L - clear else
                        f"the top y = {H:g}")
                raise ValueError(f"structure '{n}' spans x = {lo[0]:g} to {hi[0]:g}, y up to "
                                 f"{hi[1]:g} m and leaves the domain or comes within two cells "
                                 f"({clear:g} m) of {side}; move it inside [{clear:g}, "
                                 f"{L - clear:g}] × (bed, {H - clear:g}] m or enlarge the domain")
            sp = self.particles.spacing
            if h < 4.0 * sp:
                raise ValueError(f"structure '{n}': cells of {h:g} m along it (structures.size, "
                                 f"else mesh.size_surface or mesh.size) hold about "
                                 f"{0.433 * h * h / sp ** 2:.2g} particles of spacing {sp:g} "
                                 "each, too few to carry the flow past the body; use a size of "
                                 f"at least {4.0 * sp:g} m (4 particle spacings)")
            width = geo.min_width(v)
            if width < 2.0 * h:
                raise ValueError(f"structure '{n}' is {width:.4g} m thick at its thinnest, "
                                 f"thinner than two cells (2 × {h:g} m); make it thicker or "
                                 f"set its size ≤ {width / 2.0:.4g} (structures.size)")
            # the outline against the bed: clear of it (a deck) or standing on it
            t = np.linspace(0.0, 1.0, 65)[:-1]
            e = b.edges
            pts = (e[:, 0, None, :] + t[None, :, None] * (e[:, 1] - e[:, 0])[:, None, :]
                   ).reshape(-1, 2)
            zb = np.interp(pts[:, 0], bed_line[:, 0], bed_line[:, 1])
            above = pts[:, 1] > zb
            if not above.any():
                raise ValueError(f"structure '{n}' lies wholly under the bed; raise it into "
                                 "the water or remove it")
            turns = int(np.sum(above != np.roll(above, 1)))
            if turns > 2:
                raise ValueError(f"structure '{n}' cuts the bed: the bed passes into and out "
                                 f"of it {turns // 2} times (a bar or step through the body); "
                                 "reshape it so one stretch of it stands on the bed (its part "
                                 "below the bed is ground) or lift it clear of the bed")
            if turns == 0:
                gap = geo.polyline_distance(v, bed_line)
                if gap < 2.0 * h:
                    raise ValueError(f"structure '{n}' cuts the bed: it floats {gap:.4g} m above "
                                     f"the bed, less than two cells (2 × {h:g} m), a gap the "
                                     "mesh cannot fill; lower it into the bed (it then stands "
                                     f"on it) or raise it by {2.0 * h - gap:.4g} m or more")
            for i, pt in enumerate(st.probes):
                p = np.asarray(pt, dtype=float)
                d = geo.nearest_on_outline(v, p)[1]
                if d > 2.0 * h:
                    raise ValueError(f"structure '{n}': probes[{i}] = {pt} is {d:.4g} m from "
                                     f"the body's outline, more than two cells (2 × {h:g} m); "
                                     "put the probe on the face it measures")
                if p[1] < float(np.interp(p[0], bed_line[:, 0], bed_line[:, 1])):
                    raise ValueError(f"structure '{n}': probes[{i}] = {pt} lies under the bed; "
                                     "put it on the wetted face")
        for i in range(len(bodies)):
            for j in range(i + 1, len(bodies)):
                d = geo.outline_distance(bodies[i].vertices, bodies[j].vertices)
                inside = (bodies[i].contains(bodies[j].vertices[:1]).any()
                          or bodies[j].contains(bodies[i].vertices[:1]).any())
                gap = 2.0 * max(cells[i], cells[j])
                if d < gap or inside:
                    what = "overlap" if d == 0.0 or inside else f"are {d:.4g} m apart"
                    raise ValueError(f"structures '{sts[i].name}' and '{sts[j].name}' {what}; "
                                     f"keep them two cells ({gap:g} m) apart or merge them into"
                                     " one polygon")
        for i, w in enumerate(self.initial.water):
            xy = w.outline()
            pts, _ = self._lattice_in(xy.min(axis=0), xy.max(axis=0))
            pts = pts[w.contains(pts)] if len(pts) else pts
            for st, b in zip(sts, bodies):
                if len(pts) and bool(b.contains(pts).any()):
                    raise ValueError(f"initial.water[{i}] reaches into structure '{st.name}': "
                                     "no water can start inside a solid body; trim the water "
                                     "body to end at the structure's face")
        wm = self.wavemaker
        if wm is not None:
            x_first = min(float(b.vertices[:, 0].min()) for b in bodies)
            first = min(zip(bodies, cells), key=lambda bc: float(bc[0].vertices[:, 0].min()))
            limit = x_first - 2.0 * first[1]
            if wm.zone_length is None or wm.zone_length > limit:
                now = ("the whole flume moves with the paddle (no wavemaker.zone_length)"
                       if wm.zone_length is None else
                       f"wavemaker.zone_length = {wm.zone_length:g} reaches within two cells of"
                       f" it")
                raise ValueError(f"structure '{first[0].name}' sits in the paddle's moving zone"
                                 f" (it starts at x = {x_first:g} m and {now}); set "
                                 f"wavemaker.zone_length ≤ {limit:.4g} so the mesh around the "
                                 "bodies stays put")
        if ov is not None:
            for c in ov.crests:
                if c not in names:
                    raise ValueError(f"overtopping.crests names '{c}', which is no structure; "
                                     f"use one of {names}")
            for i, (x, yc) in enumerate(ov.lines):
                if not 0.0 < x < L:
                    raise ValueError(f"overtopping.lines[{i}] = [{x:g}, {yc:g}]: x is outside "
                                     f"the flume (0 to {L:g} m)")
                zb = float(np.interp(x, bed_line[:, 0], bed_line[:, 1]))
                if zb < yc:
                    cover = geo.vertical_cover(bodies, x)
                    if not any(a <= zb + 1e-9 and b >= yc - 1e-9 for a, b in cover):
                        raise ValueError(f"overtopping.lines[{i}] = [{x:g}, {yc:g}]: below the "
                                         f"crest no body closes the line (bed at {zb:g} m), so "
                                         "water would pass under it uncounted; put the line "
                                         "over a structure standing on the bed")
        return self

    @model_validator(mode="after")
    def _check_outflows(self) -> "Case":
        """Outflow boxes inside the flume, at least two particle spacings each way, apart from
        each other and the structures, holding none of the initial water, and (with
        [overtopping]) landward of every crest line, so they take only water that went over."""
        from ..mesh import bodies as geo

        if not self.outflows:
            return self
        L, H, sp = self.domain.length, self.domain.height, self.particles.spacing
        tol = 1e-9 * max(L, H)
        names = [o.name for o in self.outflows]
        prof = self.bed.profile() if self.bed is not None else None
        bodies = [st.body() for st in self.structures]
        crests = []
        if self.overtopping is not None:
            by_name = {b.name: b for b in bodies}
            crests = [(f"the top of structure '{c}'", by_name[c].top()[0])
                      for c in self.overtopping.crests if c in by_name]
            crests += [(f"overtopping.lines[{i}]", float(x))
                       for i, (x, _) in enumerate(self.overtopping.lines)]
        for i, o in enumerate(self.outflows):
            key, (x0, y0, x1, y1) = f"outflows[{i}].box = {o.box}", o.box
            if names.count(o.name) > 1:
                raise ValueError(f"two outflows are named '{o.name}': give each its own name "
                                 "(outflows.name)")
            if x0 < -tol or x1 > L + tol or y1 > H + tol:
                raise ValueError(f"{key} leaves the domain [0, {L:g}] × (bed, {H:g}] m "
                                 "(domain.length × domain.height); move or shrink it inside")
            if min(x1 - x0, y1 - y0) < 2.0 * sp:
                raise ValueError(f"{key} is narrower than two particle spacings (2 × "
                                 f"particles.spacing = {2.0 * sp:g} m) in x or y, so water could "
                                 "cross it between steps; widen it")
            xs = np.linspace(x0, x1, 65)
            if prof is not None and bool(np.all(prof(xs) >= y1 - tol)):
                raise ValueError(f"{key} lies wholly under the bed; raise its top (y1) above "
                                 "the bed")
            for b in bodies:
                if geo.area_in_box(b.vertices, o.box) > 1e-9 * (x1 - x0) * (y1 - y0):
                    raise ValueError(f"{key} overlaps structure '{b.name}'; end the box at "
                                     "the structure's face (it may touch it)")
            for what, xc in crests:
                if x0 < xc - tol:
                    raise ValueError(f"{key} starts at x0 = {x0:g} m, seaward of {what} at "
                                     f"x = {xc:g} m, so it would take water that never went "
                                     f"over; set x0 ≥ {xc:g}")
            for j in range(i):
                a, b = self.outflows[j].box, o.box
                if min(a[2], b[2]) > max(a[0], b[0]) and min(a[3], b[3]) > max(a[1], b[1]):
                    raise ValueError(f"outflows '{self.outflows[j].name}' and '{o.name}' "
                                     "overlap; a particle is taken by one only: merge the "
                                     "boxes or move them apart")
            # the initial water: the still water above the bed, and the water bodies
            pts, _ = self._lattice_in((x0, y0), (x1, y1))
            if len(pts):
                pts = pts[(pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0)
                          & (pts[:, 1] < y1)]
            if len(pts):
                if prof is not None:
                    pts = pts[pts[:, 1] > prof(pts[:, 0])]
                if bodies:
                    pts = pts[~geo.inside_any(bodies, pts)]
                wet = (pts[:, 1] < self.initial.eta0(pts[:, 0], L) if self.initial.depth
                       is not None else np.zeros(len(pts), dtype=bool))
                for w in self.initial.water:
                    wet |= w.contains(pts)
                if bool(wet.any()):
                    p = pts[np.flatnonzero(wet)[0]]
                    raise ValueError(f"{key} holds initial water (at ({p[0]:.4g}, {p[1]:.4g}) "
                                     "m), which it would take out at the first step; put the "
                                     "box where the water starts dry (above initial.depth, "
                                     "behind the structure)")
        return self

    @model_validator(mode="after")
    def _check_waves(self) -> "Case":
        """The paddle's wave against the water it is made in: a period whose kd the linear
        theories and the mesh can carry, a height that is more than noise, a moving zone of
        at least two cells."""
        wm = self.wavemaker
        if wm is None:
            return self
        d = self.initial.depth - (float(self.bed.xz[0, 1]) if self.bed is not None else 0.0)
        g = self.fluid.gravity
        for key in ("period", "tp"):
            T = getattr(wm, key)
            if T is None or (key == "period" and wm.motion not in ("regular", "sinusoid")) \
                    or (key == "tp" and wm.motion != "irregular"):
                continue
            x = 2.0 * math.pi / T * math.sqrt(d / g)            # ω √(d/g)
            # Guo (2002)'s explicit fit to ω² d/g = kd tanh kd (shallow: kd → x)
            kd = (x * x / (-math.expm1(-x ** 2.4908)) ** (1 / 2.4908) if x > 1e-100
                  else x)
            lo, hi = KD_RANGE
            if not (lo <= kd <= hi):
                t_lo = 2 * math.pi * math.sqrt(d / g) / _omega_root(hi)
                t_hi = 2 * math.pi * math.sqrt(d / g) / _omega_root(lo)
                raise ValueError(f"wavemaker.{key} = {T!r} s in water {d:g} m deep "
                                 f"(initial.depth) makes kd = {kd:.3g}, outside {lo:g} to "
                                 f"{hi:g} (the paddle theories and a mesh of the flume's "
                                 f"size); use wavemaker.{key} between {t_lo:.3g} and "
                                 f"{t_hi:.3g} s")
        for key in ("height", "hs"):
            H = getattr(wm, key)
            if H is not None and wm.motion in ("regular", "irregular") \
                    and H > MAX_TRAIN_HEIGHT * d:
                raise ValueError(f"wavemaker.{key} = {H!r} m is more than {MAX_TRAIN_HEIGHT:g} × "
                                 f"the depth at the paddle ({d:g} m): such a wave breaks at the "
                                 f"paddle; use wavemaker.{key} ≤ {MAX_TRAIN_HEIGHT * d:.4g}")
            if H is not None and H < MIN_RELATIVE_HEIGHT * d:
                raise ValueError(f"wavemaker.{key} = {H!r} m is below {MIN_RELATIVE_HEIGHT:g} × "
                                 f"the depth at the paddle ({d:g} m): a wave that small is "
                                 "lost in the particles' noise; use wavemaker."
                                 f"{key} ≥ {MIN_RELATIVE_HEIGHT * d:.3g}")
        if wm.motion == "irregular" and wm.duration is not None and wm.tp is not None \
                and wm.duration > MAX_REPEATS_PER_PEAK * wm.tp:
            raise ValueError(f"wavemaker.duration = {wm.duration!r} s is more than "
                             f"{MAX_REPEATS_PER_PEAK:.0e} peak periods (wavemaker.tp = {wm.tp:g} s):"
                             " the signal would need that many components per period; use a "
                             "duration of the run's length (leave it out) or a few times it")
        Lz = wm.zone_length
        if Lz is not None:
            if self.mesh.kind == "structured":
                cell = self.domain.length / self.mesh.nx
            elif self.mesh.kind == "gmsh":
                cell = self.mesh.size
            else:
                cell = 0.0
            if Lz < 2.0 * cell:
                raise ValueError(f"wavemaker.zone_length = {Lz!r} m is shorter than two cells "
                                 f"({2 * cell:g} m, mesh.size or domain.length / mesh.nx): the "
                                 "zone that moves with the piston needs cells of its own; use "
                                 f"wavemaker.zone_length ≥ {2 * cell:g}")
        return self

    @model_validator(mode="after")
    def _check_costs(self) -> "Case":
        """What the machine can hold and what the clock can do: the particle and cell counts
        against the machine's memory, and output intervals no shorter than a time step."""
        L, H = self.domain.length, self.domain.height
        sp = self.particles.spacing
        n_part = L * H / sp ** 2               # water and air fill the domain
        m = self.mesh
        cells, h_min = None, None
        if m.kind == "structured":
            dy = min(H / m.ny, m.size_surface or H)
            cells = m.nx * m.ny * (4 if m.diagonal == "crossed" else 2)
            h_min = math.sqrt((L / m.nx) * dy / (2.0 if m.diagonal == "crossed" else 1.0))
        elif m.kind == "gmsh":
            hs = m.size_surface or m.size
            cells = L * H / (0.433 * hs * hs)
            h_min = 0.5 * hs
        need = n_part * BYTES_PER_PARTICLE + (cells or 0) * BYTES_PER_CELL
        mem = machine_memory()
        if mem is not None and need > 0.8 * mem:
            sp_min = math.sqrt(L * H * BYTES_PER_PARTICLE / max(0.4 * mem, 1.0))
            raise ValueError(
                f"particles.spacing = {sp:g} over domain.length × domain.height = {L:g} × "
                f"{H:g} m seeds about {n_part:.3g} particles"
                + (f" in about {cells:.3g} cells (mesh.nx, mesh.ny / mesh.size)" if cells else "")
                + f": about {need / 2**30:.3g} GiB, more than this machine's "
                f"{mem / 2**30:.3g} GiB; use particles.spacing ≥ {sp_min:.3g} m, a coarser "
                "mesh or a smaller domain")
        tm = self.time
        if tm.dt is not None:
            dt, what = tm.dt, f"time.dt = {tm.dt:g} s"
        elif h_min is not None:
            g = self.fluid.gravity
            dt = 0.1 * (tm.gravity_cfl or 0.025) * math.sqrt(h_min / g)
            what = (f"the adaptive first step, at least {dt:.3g} s (0.1 × time.gravity_cfl "
                    f"× √(h/g) on the smallest cells)")
        else:
            dt, what = tm.dt_min, f"time.dt_min = {tm.dt_min:g} s"
        for name, v in (("output.interval", self.output.interval),
                        ("output.fields_interval", self.output.fields_interval),
                        ("output.particles_interval", self.output.particles_interval),
                        ("checkpoint.interval", self.checkpoint.interval)):
            if v is not None and 0 < v < dt * (1.0 - 1e-9):
                off = "" if name == "output.interval" else " (0 turns it off)"
                raise ValueError(f"{name} = {v:g} s is shorter than a time step ({what}): "
                                 f"outputs cannot come more often than steps; use {name} ≥ "
                                 f"{dt:.3g}{off}")
        return self

    # ---- derived numbers -------------------------------------------------------------------
    @property
    def cell_size(self) -> tuple[float, float]:
        """(dx, dy) of a structured mesh's cells; dy is the rows' height away from the surface
        band when the mesh has one (mesh.size_surface gives the band's)."""
        if self.mesh.kind != "structured":
            raise ValueError("cell_size is defined for mesh.kind = 'structured' only")
        return self.domain.length / self.mesh.nx, self.domain.height / self.mesh.ny
