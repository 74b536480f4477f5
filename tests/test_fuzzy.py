"""Tests for the exact Mamdani engine and the Table-1 gain scheduler (seacrane.control.fuzzy)."""

from __future__ import annotations

import random
from fractions import Fraction

import numpy as np
import pytest

from seacrane.control.fuzzy import (
    TABLE1_GAIN_LABELS,
    TABLE1_ROWS,
    TABLE1_S_DOT_LABELS,
    TABLE1_S_LABELS,
    FuzzyGainScheduler,
    FuzzyVariable,
    MamdaniSystem,
    TriangularSet,
    clipped_centroid,
    table1_gain_system,
    table1_rules,
)
from seacrane.errors import SeacraneInputError

FIXTURES = [
    ((0.0, 0.0), Fraction(25, 2)),
    ((0.1, 0.5), Fraction(2420, 111)),
    ((-0.2, 1.5), Fraction(465, 28)),
    ((0.3, 2.0), Fraction(75, 2)),
    ((0.05, -0.7), Fraction(2795, 126)),
]


@pytest.fixture(scope="module")
def system() -> MamdaniSystem:
    return table1_gain_system()


@pytest.fixture(scope="module")
def fast() -> FuzzyGainScheduler:
    return FuzzyGainScheduler()


def _random_points(n: int, seed: int, widen: float = 1.3) -> list[tuple[float, float]]:
    """Random (s, s_dot), some outside the universes, some on set centres."""
    rng = random.Random(seed)
    pts = [(rng.uniform(-0.3, 0.3) * widen, rng.uniform(-2.0, 2.0) * widen) for _ in range(n)]
    centres_s = [-0.3, -0.15, 0.0, 0.15, 0.3]
    centres_sd = [-2.0, -1.0, 0.0, 1.0, 2.0]
    pts += [(cs, rng.uniform(-2.0, 2.0)) for cs in centres_s]
    pts += [(rng.uniform(-0.3, 0.3), csd) for csd in centres_sd]
    pts += [(cs, csd) for cs in centres_s for csd in centres_sd]
    return pts


def _brute_force(sys_: MamdaniSystem, *inputs: float, n: int = 1_000_001) -> float:
    """Centroid on a dense grid (midpoint rule), independent of the exact algorithm.

    The midpoint rule on ``n - 1`` cells stays O(h²) accurate when a shoulder's vertical
    side sits on a cell edge (the sets' feet here are on the edges).
    """
    out = sys_.output
    edges = np.linspace(out.lo, out.hi, n)
    x = 0.5 * (edges[1:] + edges[:-1])
    mu = np.zeros_like(x)
    for label, w in sys_.output_levels(*inputs).items():
        if w <= 0.0:
            continue
        st = out.term(label)
        rise = np.ones_like(x) if st.b == st.a else (x - st.a) / (st.b - st.a)
        fall = np.ones_like(x) if st.c == st.b else (st.c - x) / (st.c - st.b)
        tri = np.clip(np.minimum(rise, fall), 0.0, 1.0)
        tri[(x < st.a) | (x > st.c)] = 0.0
        mu = np.maximum(mu, np.minimum(w, tri))
    return float(np.sum(x * mu) / np.sum(mu))


# --------------------------------------------------------------------------------------
# Membership functions and variables
# --------------------------------------------------------------------------------------


def test_triangle_membership() -> None:
    t = TriangularSet("T", 1.0, 2.0, 4.0)
    assert t.membership(0.0) == 0.0
    assert t.membership(1.0) == 0.0
    assert t.membership(1.5) == pytest.approx(0.5)
    assert t.membership(2.0) == 1.0
    assert t.membership(3.0) == pytest.approx(0.5)
    assert t.membership(4.0) == 0.0
    assert t.membership(5.0) == 0.0


def test_shoulders() -> None:
    left = TriangularSet("L", 0.0, 0.0, 2.0)
    assert left.membership(0.0) == 1.0
    assert left.membership(1.0) == pytest.approx(0.5)
    assert left.membership(-1e-12) == 0.0
    right = TriangularSet("R", 0.0, 2.0, 2.0)
    assert right.membership(2.0) == 1.0
    assert right.membership(1.0) == pytest.approx(0.5)
    assert right.membership(2.0 + 1e-12) == 0.0


def test_evenly_spaced_structure() -> None:
    v = FuzzyVariable.evenly_spaced("s", -0.3, 0.3, TABLE1_S_LABELS)
    assert v.labels == TABLE1_S_LABELS
    assert (v.lo, v.hi) == (-0.3, 0.3)
    nb, nm, ze, pm, pb = v.sets
    assert (nb.a, nb.b) == (-0.3, -0.3) and nb.c == pytest.approx(-0.15)
    assert (pb.b, pb.c) == (0.3, 0.3) and pb.a == pytest.approx(0.15)
    assert (ze.a, ze.b, ze.c) == pytest.approx((-0.15, 0.0, 0.15))
    assert nm.b == pytest.approx(-0.15) and pm.b == pytest.approx(0.15)
    # strong partition: memberships sum to one on the universe
    for x in np.linspace(-0.3, 0.3, 101):
        assert sum(v.memberships(float(x)).values()) == pytest.approx(1.0)


def test_variable_clips_inputs() -> None:
    v = FuzzyVariable.evenly_spaced("s", -0.3, 0.3, TABLE1_S_LABELS)
    assert v.clip(5.0) == 0.3
    assert v.clip(-5.0) == -0.3
    assert v.memberships(1.0) == v.memberships(0.3)
    assert v.memberships(1.0)["PB"] == 1.0


def test_table1_system_sets(system: MamdaniSystem) -> None:
    s, sd = system.inputs
    assert (s.name, sd.name, system.output.name) == ("s", "s_dot", "gain")
    assert s.labels == TABLE1_S_LABELS and sd.labels == TABLE1_S_DOT_LABELS
    assert system.output.labels == TABLE1_GAIN_LABELS
    assert (sd.lo, sd.hi) == (-2.0, 2.0)
    assert [st.b for st in system.output.sets] == pytest.approx([10, 17.5, 25, 32.5, 40])
    assert len(system.rules) == 25


# --------------------------------------------------------------------------------------
# Table 1: orientation and fixtures
# --------------------------------------------------------------------------------------


def test_table1_orientation() -> None:
    rules = table1_rules()
    assert len(rules) == 25
    # keys are (s, s_dot); the printed table has s_dot as rows and s as columns
    assert rules[("PB", "NB")] == "PVS"  # row s_dot = NB, column s = PB
    assert rules[("NB", "NB")] == "PVB"
    assert rules[("ZE", "ZE")] == "PVS"
    assert rules[("NB", "PB")] == "PVS"  # row s_dot = PB, column s = NB
    assert rules[("PM", "NM")] == "PVS"
    assert rules[("NM", "PM")] == "PVS"
    assert rules[("ZE", "NB")] == "PB"
    assert rules[("PB", "NM")] == "PS"


@pytest.mark.parametrize(("point", "expected"), FIXTURES)
def test_fixtures_reference(system: MamdaniSystem, point, expected) -> None:
    assert system.evaluate(*point) == pytest.approx(float(expected), abs=1e-9)


@pytest.mark.parametrize(("point", "expected"), FIXTURES)
def test_fixtures_fast(fast: FuzzyGainScheduler, point, expected) -> None:
    assert fast(*point) == pytest.approx(float(expected), abs=1e-9)


def test_table1_is_point_symmetric() -> None:
    """Check the table itself: entry (s, s_dot) equals entry (-s, -s_dot)."""
    grid = [row for _, row in TABLE1_ROWS]
    n = len(grid)
    for i in range(n):
        for j in range(n):
            assert grid[i][j] == grid[n - 1 - i][n - 1 - j]
    # the ZE row and the ZE column are mirror-symmetric on their own
    assert grid[2] == grid[2][::-1]
    column_ze = [row[2] for row in grid]
    assert column_ze == column_ze[::-1]


def test_gain_point_symmetry(system: MamdaniSystem, fast: FuzzyGainScheduler) -> None:
    for s, sd in _random_points(500, seed=3):
        assert fast(s, sd) == pytest.approx(fast(-s, -sd), abs=1e-12)
        assert system.evaluate(s, sd) == pytest.approx(system.evaluate(-s, -sd), abs=1e-12)


# --------------------------------------------------------------------------------------
# Fast path == reference
# --------------------------------------------------------------------------------------


def test_fast_matches_reference(system: MamdaniSystem, fast: FuzzyGainScheduler) -> None:
    assert fast.is_fast
    worst = 0.0
    for s, sd in _random_points(5000, seed=1):
        worst = max(worst, abs(fast(s, sd) - system.evaluate(s, sd)))
    assert worst <= 1e-12


def test_fast_matches_reference_other_ranges() -> None:
    sys_ = table1_gain_system((-1.0, 0.5), (-3.0, 7.0), (5.0, 45.0))
    f = FuzzyGainScheduler.from_table1((-1.0, 0.5), (-3.0, 7.0), (5.0, 45.0))
    assert f.is_fast
    rng = random.Random(7)
    for _ in range(2000):
        s, sd = rng.uniform(-1.2, 0.7), rng.uniform(-4.0, 8.0)
        assert f(s, sd) == pytest.approx(sys_.evaluate(s, sd), abs=1e-12)


def test_fast_with_unsorted_sets_and_sparse_rules() -> None:
    """Strong partitions listed out of order, incomplete rule base."""
    a = FuzzyVariable.evenly_spaced("a", 0.0, 1.0, ["L", "M", "H"])
    a = FuzzyVariable("a", (a.sets[2], a.sets[0], a.sets[1]))
    b = FuzzyVariable.evenly_spaced("b", -1.0, 1.0, ["N", "Z", "P"])
    out = FuzzyVariable.evenly_spaced("y", 0.0, 10.0, ["lo", "mid", "hi", "top"])
    out = FuzzyVariable("y", tuple(reversed(out.sets)))
    rules = {
        ("L", "N"): "top",
        ("L", "Z"): "lo",
        ("M", "Z"): "mid",
        ("H", "P"): "hi",
        ("M", "P"): "top",
        ("H", "N"): "lo",
    }
    sys_ = MamdaniSystem((a, b), out, rules)
    f = FuzzyGainScheduler(sys_)
    assert f.is_fast
    rng = random.Random(11)
    n_ok = 0
    for _ in range(3000):
        x, y = rng.uniform(-0.2, 1.2), rng.uniform(-1.2, 1.2)
        try:
            ref = sys_.evaluate(x, y)
        except SeacraneInputError:
            with pytest.raises(SeacraneInputError, match="no rule fires"):
                f(x, y)
            continue
        assert f(x, y) == pytest.approx(ref, abs=1e-12)
        n_ok += 1
    assert n_ok > 2000


def _overlapping_system() -> MamdaniSystem:
    """Not a strong partition: wide overlaps, an interior shoulder, asymmetric sets."""
    x1 = FuzzyVariable(
        "x1",
        (
            TriangularSet("A", -1.0, -1.0, 0.8),
            TriangularSet("B", -0.7, 0.1, 1.0),
            TriangularSet("C", 0.2, 1.0, 1.0),
        ),
    )
    x2 = FuzzyVariable("x2", (TriangularSet("D", 0.0, 0.5, 3.0), TriangularSet("E", 1.0, 3.0, 3.0)))
    y = FuzzyVariable(
        "y",
        (
            TriangularSet("p", 0.0, 0.0, 6.0),
            TriangularSet("q", 1.0, 4.0, 9.0),
            TriangularSet("r", 3.0, 5.0, 5.5),
            TriangularSet("s", 4.0, 7.0, 7.0),
            TriangularSet("t", 6.5, 10.0, 10.0),
        ),
    )
    rules = {
        ("A", "D"): "p",
        ("A", "E"): "r",
        ("B", "D"): "q",
        ("B", "E"): "s",
        ("C", "D"): "t",
        ("C", "E"): "q",
    }
    return MamdaniSystem((x1, x2), y, rules)


def test_general_path_matches_reference() -> None:
    sys_ = _overlapping_system()
    f = FuzzyGainScheduler(sys_)
    assert not f.is_fast
    rng = random.Random(5)
    for _ in range(2000):
        x, y = rng.uniform(-1.2, 1.2), rng.uniform(-0.2, 3.2)
        try:
            ref = sys_.evaluate(x, y)
        except SeacraneInputError:
            continue
        assert f(x, y) == pytest.approx(ref, abs=1e-12)


# --------------------------------------------------------------------------------------
# Exact centroid against analytic values and a dense numeric grid
# --------------------------------------------------------------------------------------


def test_centroid_of_single_sets() -> None:
    t = TriangularSet("T", 1.0, 2.0, 6.0)
    assert clipped_centroid([(t, 1.0)]) == pytest.approx(3.0, abs=1e-14)
    sh = TriangularSet("S", 10.0, 10.0, 17.5)
    assert clipped_centroid([(sh, 1.0)]) == pytest.approx(12.5, abs=1e-14)
    # a clipped symmetric triangle keeps its centre
    sym = TriangularSet("Y", -2.0, 0.0, 2.0)
    assert clipped_centroid([(sym, 0.3)]) == pytest.approx(0.0, abs=1e-14)
    # clipped to a trapezoid: (a, x1, x2, c) = (0, 0.5, 1.5, 2) at height 0.5 -> centre 1
    assert clipped_centroid([(TriangularSet("Z", 0, 1, 2), 0.5)]) == pytest.approx(1.0)
    with pytest.raises(SeacraneInputError, match="rules"):
        clipped_centroid([(t, 0.0)])


def test_reference_matches_dense_grid(system: MamdaniSystem) -> None:
    for s, sd in _random_points(60, seed=2)[:80]:
        assert system.evaluate(s, sd) == pytest.approx(_brute_force(system, s, sd), abs=1e-6)


def test_overlapping_system_matches_dense_grid() -> None:
    sys_ = _overlapping_system()
    rng = random.Random(9)
    checked = 0
    while checked < 40:
        x, y = rng.uniform(-1.0, 1.0), rng.uniform(0.0, 3.0)
        if max(sys_.output_levels(x, y).values()) <= 0.0:
            continue
        assert sys_.evaluate(x, y) == pytest.approx(_brute_force(sys_, x, y), abs=1e-6)
        checked += 1


# --------------------------------------------------------------------------------------
# Clipping, limits, monotonicity
# --------------------------------------------------------------------------------------


def test_clipping_outside_range(system: MamdaniSystem, fast: FuzzyGainScheduler) -> None:
    for f in (system.evaluate, fast):
        assert f(5.0, 10.0) == f(0.3, 2.0) == pytest.approx(37.5, abs=1e-12)
        assert f(-5.0, -10.0) == f(-0.3, -2.0) == pytest.approx(37.5, abs=1e-12)
        assert f(1.0, -3.0) == f(0.3, -2.0) == pytest.approx(12.5, abs=1e-12)
        assert f(-1.0, 3.0) == f(-0.3, 2.0) == pytest.approx(12.5, abs=1e-12)
        assert f(0.1, 99.0) == f(0.1, 2.0)
        assert f(-7.0, 0.4) == f(-0.3, 0.4)
        assert f(1e300, 0.0) == f(0.3, 0.0)


def test_gain_within_limits(fast: FuzzyGainScheduler) -> None:
    # centroids of the end shoulders bound the output
    for s, sd in _random_points(3000, seed=4, widen=2.0):
        assert 12.5 - 1e-12 <= fast(s, sd) <= 37.5 + 1e-12


def test_monotone_along_axes(fast: FuzzyGainScheduler) -> None:
    """Row ZE and column ZE read PB PM PVS PM PB: k̂ grows with |s| and with |s_dot|."""
    u = np.linspace(0.0, 1.0, 1001)
    for fn in (
        lambda t: fast(0.3 * t, 0.0),
        lambda t: fast(-0.3 * t, 0.0),
        lambda t: fast(0.0, 2.0 * t),
        lambda t: fast(0.0, -2.0 * t),
        lambda t: fast(0.3 * t, 2.0 * t),
        lambda t: fast(-0.3 * t, -2.0 * t),
    ):
        v = np.array([fn(float(t)) for t in u])
        assert np.all(np.diff(v) > 0.0)
    assert fast(0.15, 0.0) == pytest.approx(25.0, abs=1e-12)
    assert fast(0.0, 1.0) == pytest.approx(25.0, abs=1e-12)
    assert fast(0.3, 0.0) == pytest.approx(32.5, abs=1e-12)
    assert fast(0.0, -2.0) == pytest.approx(32.5, abs=1e-12)


def test_axis_mirror_symmetry(fast: FuzzyGainScheduler) -> None:
    rng = random.Random(8)
    for _ in range(500):
        s, sd = rng.uniform(-0.3, 0.3), rng.uniform(-2.0, 2.0)
        assert fast(s, 0.0) == pytest.approx(fast(-s, 0.0), abs=1e-12)
        assert fast(0.0, sd) == pytest.approx(fast(0.0, -sd), abs=1e-12)


# --------------------------------------------------------------------------------------
# Validation
# --------------------------------------------------------------------------------------


def test_bad_triangle() -> None:
    with pytest.raises(SeacraneInputError, match="NB"):
        TriangularSet("NB", 3.0, 2.0, 1.0)
    with pytest.raises(SeacraneInputError, match="NB"):
        TriangularSet("NB", 0.0, 2.0, 1.0)
    with pytest.raises(SeacraneInputError, match="NB"):
        TriangularSet("NB", 1.0, 1.0, 1.0)
    with pytest.raises(SeacraneInputError, match=r"NB\.b"):
        TriangularSet("NB", 0.0, float("nan"), 1.0)


def test_bad_variables() -> None:
    with pytest.raises(SeacraneInputError, match="s_dot"):
        FuzzyVariable.evenly_spaced("s_dot", 2.0, 2.0, TABLE1_S_DOT_LABELS)
    with pytest.raises(SeacraneInputError, match="s_dot"):
        FuzzyVariable.evenly_spaced("s_dot", 2.0, -2.0, TABLE1_S_DOT_LABELS)
    with pytest.raises(SeacraneInputError, match=r"s\.lo"):
        FuzzyVariable.evenly_spaced("s", float("nan"), 1.0, TABLE1_S_LABELS)
    with pytest.raises(SeacraneInputError, match=r"s\.labels"):
        FuzzyVariable.evenly_spaced("s", 0.0, 1.0, ["ZE"])
    with pytest.raises(SeacraneInputError, match=r"x\.sets"):
        FuzzyVariable("x", ())
    t = TriangularSet("A", 0.0, 1.0, 2.0)
    with pytest.raises(SeacraneInputError, match=r"x\.sets.*unique"):
        FuzzyVariable("x", (t, t))


def test_bad_table1_ranges() -> None:
    with pytest.raises(SeacraneInputError, match="s_range"):
        table1_gain_system(s_range=(0.3, -0.3))
    with pytest.raises(SeacraneInputError, match="s_dot_range"):
        table1_gain_system(s_dot_range=(1.0, 1.0))
    with pytest.raises(SeacraneInputError, match="gain_range"):
        table1_gain_system(gain_range=(10.0, float("nan")))
    with pytest.raises(SeacraneInputError, match="gain_range"):
        table1_gain_system(gain_range=(10.0,))  # type: ignore[arg-type]


def test_unknown_labels_in_rules(system: MamdaniSystem) -> None:
    s, sd = system.inputs
    with pytest.raises(SeacraneInputError, match=r"rules.*'XX'.*'s'"):
        MamdaniSystem((s, sd), system.output, {("XX", "ZE"): "PM"})
    with pytest.raises(SeacraneInputError, match=r"rules.*'YY'.*'s_dot'"):
        MamdaniSystem((s, sd), system.output, {("ZE", "YY"): "PM"})
    with pytest.raises(SeacraneInputError, match=r"rules.*output label 'ZZ'.*'gain'"):
        MamdaniSystem((s, sd), system.output, {("ZE", "ZE"): "ZZ"})
    with pytest.raises(SeacraneInputError, match="rules"):
        MamdaniSystem((s, sd), system.output, {("ZE",): "PM"})
    with pytest.raises(SeacraneInputError, match="rules"):
        MamdaniSystem((s, sd), system.output, {})


def test_nan_inputs(system: MamdaniSystem, fast: FuzzyGainScheduler) -> None:
    nan = float("nan")
    with pytest.raises(SeacraneInputError, match="^s:"):
        system.evaluate(nan, 0.0)
    with pytest.raises(SeacraneInputError, match="^s_dot:"):
        system.evaluate(0.0, nan)
    with pytest.raises(SeacraneInputError, match="^s:"):
        fast(nan, 0.0)
    with pytest.raises(SeacraneInputError, match="^s_dot:"):
        fast(0.0, nan)
    with pytest.raises(SeacraneInputError, match="^s_dot:"):
        fast(0.0, "abc")  # type: ignore[arg-type]
    general = FuzzyGainScheduler(_overlapping_system())
    with pytest.raises(SeacraneInputError, match="^x2:"):
        general(0.0, nan)
    with pytest.raises(SeacraneInputError, match="inputs"):
        system.evaluate(0.0)


def test_scheduler_needs_two_inputs() -> None:
    v = FuzzyVariable.evenly_spaced("v", 0.0, 1.0, ["L", "H"])
    one = MamdaniSystem((v,), v, {("L",): "H", ("H",): "L"})
    with pytest.raises(SeacraneInputError, match="system.inputs"):
        FuzzyGainScheduler(one)
    with pytest.raises(SeacraneInputError, match="system"):
        FuzzyGainScheduler("table1")  # type: ignore[arg-type]


def test_one_input_system_reference() -> None:
    v = FuzzyVariable.evenly_spaced("v", 0.0, 1.0, ["L", "H"])
    out = FuzzyVariable.evenly_spaced("y", 0.0, 3.0, ["lo", "hi"])
    sys_ = MamdaniSystem((v,), out, {("L",): "hi", ("H",): "lo"})
    assert sys_.evaluate(0.0) == pytest.approx(2.0, abs=1e-14)
    assert sys_.evaluate(1.0) == pytest.approx(1.0, abs=1e-14)
    assert sys_.evaluate(0.5) == pytest.approx(1.5, abs=1e-14)


def test_system_is_immutable_and_hashable(system: MamdaniSystem) -> None:
    with pytest.raises(TypeError):
        system.rules[("ZE", "ZE")] = "PVB"  # type: ignore[index]
    assert hash(system) == hash(table1_gain_system())
    assert system == table1_gain_system()


# --------------------------------------------------------------------------------------
# Independent check: scikit-fuzzy
# --------------------------------------------------------------------------------------


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_against_scikit_fuzzy(system: MamdaniSystem, fast: FuzzyGainScheduler) -> None:
    skfuzzy = pytest.importorskip("skfuzzy")
    ctrl = pytest.importorskip("skfuzzy.control")

    s_ant = ctrl.Antecedent(np.linspace(-0.3, 0.3, 6001), "s")
    sd_ant = ctrl.Antecedent(np.linspace(-2.0, 2.0, 4001), "s_dot")
    gain = ctrl.Consequent(np.linspace(10.0, 40.0, 20001), "gain", defuzzify_method="centroid")
    for var, fv in ((s_ant, system.inputs[0]), (sd_ant, system.inputs[1]), (gain, system.output)):
        for st in fv.sets:
            var[st.label] = skfuzzy.trimf(var.universe, [st.a, st.b, st.c])
    rules = [ctrl.Rule(s_ant[a] & sd_ant[b], gain[c]) for (a, b), c in system.rules.items()]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)

    rng = np.random.default_rng(2024)
    pts = [(float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-2.0, 2.0))) for _ in range(300)]
    pts += [(0.4, 0.5), (-0.35, -2.5), (0.0, 0.0), (0.1, 0.5)]  # clip_to_bounds in skfuzzy
    worst = 0.0
    for s, sd in pts:
        sim.input["s"] = s
        sim.input["s_dot"] = sd
        sim.compute()
        ref = float(sim.output["gain"])
        worst = max(worst, abs(ref - system.evaluate(s, sd)), abs(ref - fast(s, sd)))
    assert worst <= 5e-7  # achieved ~1.2e-7 with a 20 001-point output universe
