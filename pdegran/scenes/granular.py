"""Scenes of the Ko-Jeong-Moon map: the paper's figures and oscillon structures."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from pde import CartesianGrid, ScalarField

from .. import paper
from ..core.validation import WALLS, check_container_spec, check_dtype, check_walls
from ..models.granular import Condition, GranularPDE, check_disc_kind, method_class
from .base import SceneBase
from .initial import Excitations, FinalStateOf, KinkOf, PatchOf, PlaneWave
from .registry import register_scene


@dataclass(frozen=True)
class OscillonStructure:
    """The localized structure a scene ends with, as the tests check it."""

    count: int
    """int: number of oscillons, counted over two consecutive steps (a period-2
    oscillon peaks in one of them)"""
    arrangement: str
    """str: their arrangement (:attr:`~pdegran.analysis.Oscillons.arrangement`)"""
    survives: tuple[int, ...] = (0, 1, 2, 3, 4)
    """tuple: the seeds among 0 to 4 for which the structure stays over the run"""


@dataclass(frozen=True)
class GranularScene(SceneBase):
    """A scene of :class:`~pdegran.GranularPDE`: conditions, R, D t_d and c, and how
    the map is computed (disc, second stage, precision; the docs' guide,
    "Speed against accuracy")."""

    radius: float = paper.RADIUS
    """float: radius R of the interaction region"""
    diffusion: float = paper.DIFFUSION
    """float: D t_d"""
    c: float = paper.C
    """float: quadratic coefficient of G"""
    disc: str = "lattice"
    """str: discretization of the interaction disc ("lattice" or "area")"""
    diffusion_method: str | None = None
    """str: how the second stage is solved (see :class:`~pdegran.GranularPDE`; None:
    the model's default, "spectral", or "container-exact" in a container)"""
    diffusion_steps: int | None = None
    """int: substeps per map step of py-pde's solvers in the second stage"""
    dtype: str = "float64"
    """str: precision of the density ("float64" or "float32")"""
    structure: OscillonStructure | None = None
    """:class:`OscillonStructure`: the localized oscillons the run ends with, if any"""
    walls: str = "periodic"
    """str: the grid's walls (:data:`~pdegran.core.validation.WALLS`): "periodic"
    (none), "box" (both
    axes), "channel" (walls at the ends of the second axis, y)"""
    container: str | None = None
    """str: the container, "circle" (the circular cell inscribed in the grid) or None"""

    settable: ClassVar[frozenset[str]] = SceneBase.settable | {
        "radius",
        "diffusion",
        "c",
        "disc",
        "diffusion_method",
        "diffusion_steps",
        "dtype",
        "walls",
        "container",
    }
    integer_fields: ClassVar[frozenset[str]] = SceneBase.integer_fields | {
        "diffusion_steps"
    }
    choice_checks: ClassVar[dict[str, Any]] = {
        "disc": check_disc_kind,
        "diffusion_method": lambda name: method_class(name).name,
        "dtype": lambda name: str(check_dtype(name)),
        "walls": check_walls,
        "container": lambda name: (
            None if name == "none" else check_container_spec(name)
        ),
    }
    """dict: the check of each settable field that names a choice"""
    field_bounds: ClassVar[dict[str, dict[str, Any]]] = SceneBase.field_bounds | {
        "radius": {"minimum": 0.0},
        "diffusion": {"minimum": 0.0},
        "c": {"minimum": 0.0},
    }
    condition_fields: ClassVar[frozenset[str]] = frozenset({"alpha", "epsilon"})
    model_title: ClassVar[str] = "Ko-Jeong-Moon map"

    def make_equation(self) -> GranularPDE:
        """The model of the scene."""
        return GranularPDE(
            conditions=self.conditions,
            radius=self.radius,
            diffusion=self.diffusion,
            c=self.c,
            disc=self.disc,
            diffusion_method=self.diffusion_method,
            diffusion_steps=self.diffusion_steps,
            container=self.container,
        )

    def make_grid(self) -> CartesianGrid:
        """The square grid of the scene, periodic or with walls."""
        length = self.size * self.spacing
        bounds = [[0, length], [0, length]]
        return CartesianGrid(bounds, self.size, periodic=list(WALLS[self.walls]))

    def prepare(self, state: ScalarField) -> ScalarField:
        """`state` in the scene's precision, with no grains outside the container."""
        if state.grid.periodic != list(WALLS[self.walls]):  # made on another grid
            state = ScalarField(self.make_grid(), state.data, label=state.label)
        inside = self.make_equation().inside(state.grid)
        if inside is not None and state.data[~inside].any():
            state = state.copy()
            state.data[~inside] = 0
        if state.dtype == self.dtype:
            return state
        # not state.copy(dtype=...): that also casts py-pde's unset ghost cells
        return ScalarField(state.grid, state.data, label=state.label, dtype=self.dtype)

    def _check_field(self, key: str, value: Any) -> Any:
        """Check a new value; the choices must be names the model knows."""
        check = self.choice_checks.get(key)
        if check is None:
            return super()._check_field(key, value)
        if value is None and key in {"container", "diffusion_method"}:
            return None
        if not isinstance(value, str):
            msg = f"{key} must be a name, not {value!r}"
            raise ValueError(msg)
        return check(value)


HIGH_MOBILITY = Condition(alpha=5, epsilon=-3)
LOW_MOBILITY = Condition(alpha=5, epsilon=3)

register_scene(
    GranularScene(
        name="squares",
        figure="Fig. 2a/3a",
        shows="f/2 squares from a flat layer at high mobility",
        description=(
            "f/2 squares from a flat layer at high mobility (alpha 3, eps -3); 64^2 "
            "holds four wavelengths, enough for 10 of 10 seeds to give squares by step "
            "100 (the paper: 128^2)"
        ),
        conditions=(Condition(alpha=3, epsilon=-3),),
        steps=100,
        size=64,
        expected="squares",
        trackers=("mobility",),
    )
)
register_scene(
    GranularScene(
        name="stripes",
        figure="Fig. 2b/3b",
        shows="f/2 labyrinthine stripes at low mobility",
        description=(
            "f/2 labyrinthine stripes at low mobility (alpha 11, eps +3); 96^2 is the "
            "smallest grid where they are labyrinthine, on 48^2 they are straight but "
            "still stripes"
        ),
        conditions=(Condition(alpha=11, epsilon=3),),
        steps=200,
        size=96,
        quick_size=48,
        disc="area",  # within 2 % of the continuum (docs/guide/accuracy.md)
        dtype="float32",
        expected="stripes",
        trackers=("mobility",),
    )
)
register_scene(
    GranularScene(
        name="hexagons",
        figure="Figs. 5-6",
        shows="hexagons from alternating high and low mobility",
        description=(
            "hexagons from alternating high (5, -3) and low (5, +3) mobility: the peak "
            "phase after the eps = -3 step, the cellular phase after eps = +3; 56^2 "
            "fits the lattice (10 of 10 seeds), 48^2 and 64^2 sometimes freeze "
            "disordered"
        ),
        conditions=(HIGH_MOBILITY, LOW_MOBILITY),
        steps=200,
        size=56,
        expected="hexagons",
        trackers=("pattern",),
    )
)
register_scene(
    GranularScene(
        name="localized-hexagons",
        figure="Fig. 7",
        shows="a localized hexagonal structure that stays",
        description=(
            "a localized hexagonal structure (a peak with a ring of about six) that "
            "stays, at alpha 1.1 alternating eps -3/+3 as in the paper, cut from a "
            "400-step hexagon run with a Gaussian window (sigma 10) around a cell of "
            "the cellular phase; narrower windows (sigma <= 7) decay, much wider ones "
            "invade; 64^2 is the smallest grid that isolates it"
        ),
        conditions=(Condition(alpha=1.1, epsilon=-3), Condition(alpha=1.1, epsilon=3)),
        steps=500,
        size=64,
        seed=0,
        expected="localized",
        trackers=("pattern",),
        initial=PatchOf("hexagons", width=10.0, steps=400, center="cell"),
    )
)
register_scene(
    GranularScene(
        name="nucleation",
        figure="Fig. 8",
        shows="growth of the localized hexagonal structure",
        description=(
            "growth of the localized hexagonal structure of 'localized-hexagons' with "
            "alpha raised from 1.1 to 1.5: new oscillons of the same phase nucleate on "
            "the hexagonal lattice, shell by shell, until hexagons fill the 64^2 "
            "domain"
        ),
        conditions=(Condition(alpha=1.5, epsilon=-3), Condition(alpha=1.5, epsilon=3)),
        steps=30,
        size=64,
        expected="hexagons",
        grows=True,
        trackers=("pattern",),
        initial=FinalStateOf("localized-hexagons"),
    )
)
register_scene(
    GranularScene(
        name="oscillon-chain",
        figure="Sec. III",
        shows="a localized chain of period-2 oscillons",
        description=(
            "a localized chain of period-2 oscillons in the hysteresis band of a "
            "single high-mobility condition (alpha 0.40, eps -3), cut from squares "
            "with a narrow window (sigma 4) around a cell; it stays for seeds 0, 1 and "
            "3, decays for 2 and 4; single oscillons, dipoles and tetramers: see "
            "'oscillon', 'dipole' and 'tetramer'"
        ),
        conditions=(Condition(alpha=0.40, epsilon=-3),),
        steps=1000,
        size=64,
        expected="localized",
        trackers=("pattern",),
        initial=PatchOf("squares", width=4.0, steps=200, center="cell"),
        structure=OscillonStructure(3, "chain", survives=(0, 1, 3)),
    )
)

# Single oscillons, dipoles and tetramers were found by studies/oscillon_search/run.py
# (studies/oscillon_search/README.md); each lives in a narrow window of
# alpha just above the lowest alpha at which its seed survives. Survival over seeds 0
# to 4 was checked by running them (tests/scenes/test_oscillon_scenes.py).
register_scene(
    GranularScene(
        name="oscillon",
        figure="Sec. III",
        shows="a single period-2 oscillon",
        description=(
            "a single period-2 oscillon (a peak, then a crater in a bright ring) at "
            "alpha 1.105, eps -1 from a Gaussian bump (10, sigma 3.5); it stays for "
            "5 of 5 seeds over 1000 steps (and 3000), for alpha 1.08 to 1.12 (1.09 to "
            "1.12 on 64^2): below the bump decays, above it invades the domain; 48^2 "
            "is the smallest grid that holds it (on 40^2 its ripples cover half)"
        ),
        conditions=(Condition(alpha=1.105, epsilon=-1),),
        steps=1000,
        size=48,
        expected="localized",
        trackers=("pattern",),
        initial=Excitations.single(10.0, 3.5),
        structure=OscillonStructure(1, "single"),
    )
)
register_scene(
    GranularScene(
        name="dipole",
        figure="Sec. III",
        shows="a dipole: two bound oscillons of opposite phase",
        description=(
            "a dipole: two bound period-2 oscillons of opposite phase, 7 apart, at "
            "alpha 1.0075, eps -1, from a bump and a crater 9 apart (15, sigma 2.5); "
            "it stays for 5 of 5 seeds over 1000 steps (and 3000), for alpha 1.0025 "
            "to 1.0125: below it decays, above it grows into a chain across the "
            "domain; 64^2 is the smallest grid that holds it (on 48^2 its ripples "
            "cover half)"
        ),
        conditions=(Condition(alpha=1.0075, epsilon=-1),),
        steps=1000,
        size=64,
        expected="localized",
        trackers=("pattern",),
        initial=Excitations.dipole(15.0, 2.5, 9.0),
        structure=OscillonStructure(2, "dipole"),
    )
)
register_scene(
    GranularScene(
        name="tetramer",
        figure="Sec. III",
        shows="a triangular tetramer of period-2 oscillons",
        description=(
            "a triangular tetramer: one period-2 oscillon with three of the opposite "
            "phase around it, 7.7 away at 120 degrees, at alpha 0.60, eps -2, from a "
            "bump with three craters 10 away (15, sigma 2.5); it stays for 5 of 5 "
            "seeds over 1000 steps (and 3000), for alpha 0.59 to 0.61 (above, the "
            "seed grows into clusters of 6 and 7); settled, it still stays at alpha "
            "0.72 (1000 steps) and grows at 0.76 ('oscillon-nucleation'); 64^2 is "
            "the smallest grid that holds it (on 48^2 its ripples cover half)"
        ),
        conditions=(Condition(alpha=0.60, epsilon=-2),),
        steps=1000,
        size=64,
        expected="localized",
        trackers=("pattern",),
        initial=Excitations.tetramer(15.0, 2.5, 10.0),
        structure=OscillonStructure(4, "tetramer"),
    )
)
register_scene(
    GranularScene(
        name="oscillon-nucleation",
        figure="Sec. III",
        shows="growth past the upper stability limit at eps < 0",
        description=(
            "growth past the upper stability limit at eps < 0: the settled tetramer "
            "of 'tetramer' (alpha 0.60) with alpha raised to 0.76 nucleates new "
            "oscillons next to it (4 until step 20, 5 or 6 at step 40, 14 to 17 at "
            "step 80, 18 to 21 at step 300) into a disordered cluster of "
            "oscillons and short stripe segments that covers 79 to 99 % of the "
            "64^2 domain by step 300 (5 of 5 seeds)"
        ),
        conditions=(Condition(alpha=0.76, epsilon=-2),),
        steps=300,
        size=64,
        expected="disordered",
        grows=True,
        trackers=("pattern",),
        initial=FinalStateOf("tetramer"),
    )
)
register_scene(
    GranularScene(
        name="oscillon-elongation",
        figure="Sec. III",
        shows="an oscillon elongates into stripes at eps > 0",
        description=(
            "growth at eps > 0, where the search found no stable oscillon: a "
            "Gaussian bump (20, sigma 3.5) at alpha 3.85, eps +3 is a single "
            "oscillon (a peak in a dark ring) at step 10, by step 40 it has "
            "elongated into short stripe segments, which nucleate parallel waves "
            "beside them until stripes fill the 64^2 domain by step 150 (5 of 5 "
            "seeds; at alpha 3.80 3 of 5 seeds, at 3.77 it decays)"
        ),
        conditions=(Condition(alpha=3.85, epsilon=3),),
        steps=300,
        size=64,
        expected="stripes",
        trackers=("pattern",),
        initial=Excitations.single(20.0, 3.5),
    )
)


STRAIGHT_STRIPES = GranularScene(
    name="straight-stripes",
    figure="",
    shows="straight stripes grown from a plane wave",
    description=(
        "stripes at alpha 8, eps +1 grown for 200 collisions from a cosine of five "
        "wavelengths across 64 (the stripes' own 12.8): straight, so that two domains "
        "of them meet at straight kinks (the source of the kink scene)"
    ),
    conditions=(Condition(alpha=8, epsilon=1),),
    steps=200,
    size=64,
    initial=PlaneWave(amplitude=0.5, wavelengths=5, axis=1),
    expected="stripes",
)
register_scene(
    GranularScene(
        name="kink",
        figure="Sec. I",
        shows="stripe domains of opposite phase meeting at kinks",
        description=(
            "two domains of straight f/2 stripes (alpha 8, eps +1) in opposite phase, "
            "with the stripes running across two straight fronts (in the middle and "
            "at the edge of the periodic box), followed by the kink tracker; the "
            "fronts stay where they start (1e-4 cells per collision) and annihilate "
            "in place after 126 to 130 collisions, the stripes reconnecting across "
            "them (seeds 0 and 1; at eps +3 within 12, studies/kinks); 64^2, five "
            "wavelengths"
        ),
        conditions=(Condition(alpha=8, epsilon=1),),
        steps=100,
        size=64,
        initial=KinkOf(STRAIGHT_STRIPES, axis=0),
        expected="stripes",
        trackers=("kink",),
    )
)

SQUARE_LATTICE = GranularScene(
    name="square-lattice",
    figure="",
    shows="squares grown from a square lattice",
    description=(
        "squares at alpha 3, eps -3 grown for 200 collisions from cosines of four "
        "wavelengths along both axes of 64 (16, near the squares' own 14.2): a "
        "regular lattice, so that two domains of it meet at straight kinks (the "
        "source of the kink-squares scene)"
    ),
    conditions=(Condition(alpha=3, epsilon=-3),),
    steps=200,
    size=64,
    initial=PlaneWave(amplitude=0.5, wavelengths=4, axis=(0, 1)),
    expected="squares",
)
register_scene(
    GranularScene(
        name="kink-squares",
        figure="Sec. I",
        shows="square domains of opposite phase meeting at kinks",
        description=(
            "two domains of f/2 squares (alpha 3, eps -3, a lattice of four "
            "wavelengths across 64) in opposite phase, shifted by half a wavelength "
            "along both axes, meeting at two straight fronts (in the middle and at "
            "the edge of the periodic box), followed by the kink tracker; after 30 "
            "collisions both fronts are within 0.9 of a cell of where they start "
            "(x = 1.0 and 30.9) for 5 of 5 seeds, after 40 for 3 of 5; by 50 to 60 "
            "the squares turn into stripes (studies/kinks; from five wavelengths the "
            "kinks are gone within 8 collisions); 64^2"
        ),
        conditions=(Condition(alpha=3, epsilon=-3),),
        steps=30,
        size=64,
        initial=KinkOf(SQUARE_LATTICE, axis=0),
        expected="squares",
        trackers=("kink",),
    )
)

# Walls and containers (issue 19): the paper's R and D t_d; what each shows and for
# how many of seeds 0 to 4 was measured with studies/walls/scenes.py
register_scene(
    GranularScene(
        name="box-squares",
        shows="f/2 squares meeting the walls of a box",
        description=(
            "f/2 squares (alpha 3, eps -3) in a 64^2 box with walls on both axes: "
            "squares fill it up to the walls; 5 of 5 "
            "seeds end as squares by step 100 (2 of them disordered one step earlier,"
            " while grain boundaries still move), classified on the whole box as a "
            "window"
        ),
        conditions=(Condition(alpha=3, epsilon=-3),),
        steps=100,
        size=64,
        walls="box",
        expected="squares",
    )
)
register_scene(
    GranularScene(
        name="box-stripes",
        shows="f/2 stripes meeting the walls of a box",
        description=(
            "f/2 stripes (alpha 11, eps +3) in a 96^2 box with walls on both axes: "
            "stripes meet each wall either at right angles or run along it, hardly "
            "ever obliquely: of the 20 walls of seeds 0 to 4, 9 perpendicular and 11 "
            "parallel (the share of the gradient along the wall within one wavelength"
            " of it above 2/3 or below 1/3), typically straight across the box, "
            "perpendicular to two opposite walls and parallel to the other two; "
            "stripes for 5 of 5 seeds"
        ),
        conditions=(Condition(alpha=11, epsilon=3),),
        steps=200,
        size=96,
        walls="box",
        expected="stripes",
    )
)
register_scene(
    GranularScene(
        name="channel-stripes",
        shows="f/2 stripes in a channel (walls at the ends of y)",
        description=(
            "f/2 stripes (alpha 11, eps +3) in a 96^2 channel, periodic along x with "
            "walls at the ends of y: of the 10 walls of seeds 0 to 4, 4 meet stripes "
            "at right angles, 4 have stripes along them and 2 neither; stripes for 5 "
            "of 5 seeds"
        ),
        conditions=(Condition(alpha=11, epsilon=3),),
        steps=200,
        size=96,
        walls="channel",
        expected="stripes",
    )
)
register_scene(
    GranularScene(
        name="circle-squares",
        shows="f/2 squares in a circular cell",
        description=(
            "f/2 squares (alpha 3, eps -3) in a circular cell 176 across (about 12 "
            "wavelengths) in a box, as in the experiments: polycrystalline squares "
            "inside for 5 of 5 seeds by step 100, classified in the square inscribed "
            "in the cell"
        ),
        conditions=(Condition(alpha=3, epsilon=-3),),
        steps=100,
        size=176,
        walls="box",
        container="circle",
        expected="squares",
    )
)
register_scene(
    GranularScene(
        name="circle-stripes",
        shows="f/2 stripes in a circular cell",
        description=(
            "f/2 stripes (alpha 11, eps +3) in a circular cell 160 across (about 12 "
            "wavelengths): labyrinthine stripes for 5 of 5 seeds by step 200, "
            "classified in the inscribed square"
        ),
        conditions=(Condition(alpha=11, epsilon=3),),
        steps=200,
        size=160,
        walls="box",
        container="circle",
        expected="stripes",
    )
)
register_scene(
    GranularScene(
        name="circle-hexagons",
        shows="hexagons (alternating conditions) in a circle",
        description=(
            "hexagons from alternating high (5, -3) and low (5, +3) mobility in a "
            "circular cell 160 across (about 12 wavelengths): the peak and the "
            "cellular phase alternate as on the periodic grid; hexagons in both "
            "phases for 5 of 5 seeds by step 200, classified in the inscribed square"
        ),
        conditions=(HIGH_MOBILITY, LOW_MOBILITY),
        steps=200,
        size=160,
        walls="box",
        container="circle",
        expected="hexagons",
    )
)
register_scene(
    GranularScene(
        name="circle-oscillon",
        shows="a single period-2 oscillon in a circular cell",
        description=(
            "a single period-2 oscillon (alpha 1.105, eps -1, from a Gaussian bump "
            "10, sigma 3.5, in the middle) in a circular cell 64 across: it stays, "
            "one oscillon in the middle, for 5 of 5 seeds over 1000 steps, as on the "
            "48^2 periodic grid"
        ),
        conditions=(Condition(alpha=1.105, epsilon=-1),),
        steps=1000,
        size=64,
        walls="box",
        container="circle",
        expected="localized",
        trackers=("pattern",),
        initial=Excitations.single(10.0, 3.5),
        structure=OscillonStructure(1, "single"),
    )
)


# period-4 states (studies/period4): a weak collision (alpha 0.1: hardly a grain
# moves, diffusion alone acts) between strong ones keeps the pattern's sign, so the
# pattern changes sign every second collision (f/4); two collisions of one strength,
# then two of another, imprint period 4 on an f/2 pattern
WEAK_THEN_STRONG = "a weak and a strong collision in turn (alpha 0.1 and 40, eps {eps})"
register_scene(
    GranularScene(
        name="f4-squares",
        figure="",
        shows="f/4 squares: a weak and a strong collision in turn",
        description=(
            WEAK_THEN_STRONG.format(eps=0)
            + ": squares that change sign at every strong collision and keep it "
            "at the weak one, so the state repeats every four collisions (period "
            "4 for 5 of 5 seeds, squares for 4 of 5, hexagons for seed 1; on 48^2 "
            "disordered); 64^2, 200 collisions"
        ),
        conditions=(Condition(alpha=0.1, epsilon=0), Condition(alpha=40, epsilon=0)),
        steps=200,
        size=64,
        expected="squares",
    )
)
register_scene(
    GranularScene(
        name="f4-stripes",
        figure="",
        shows="f/4 stripes: a weak and a strong collision in turn",
        description=(
            WEAK_THEN_STRONG.format(eps="+3")
            + ": stripes that change sign every second collision (period 4 and "
            "stripes for 5 of 5 seeds; on 64^2 stripes for 4 of 5); 48^2, 200 "
            "collisions"
        ),
        conditions=(Condition(alpha=0.1, epsilon=3), Condition(alpha=40, epsilon=3)),
        steps=200,
        size=48,
        expected="stripes",
    )
)
register_scene(
    GranularScene(
        name="f4-hexagons",
        figure="",
        shows="period-4 hexagons: two weak, two strong collisions",
        description=(
            "two collisions at alpha 0.5, then two at alpha 20 (eps 0): hexagons "
            "that change sign at every collision, as f/2 does, with an amplitude "
            "that follows the drive, so the state repeats every four collisions "
            "(period 4 and hexagons for 5 of 5 seeds, on 64^2 too); 48^2, 200 "
            "collisions"
        ),
        conditions=(
            Condition(alpha=0.5, epsilon=0),
            Condition(alpha=0.5, epsilon=0),
            Condition(alpha=20, epsilon=0),
            Condition(alpha=20, epsilon=0),
        ),
        steps=200,
        size=48,
        expected="hexagons",
    )
)
