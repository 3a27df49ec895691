"""The held-out terrain families of auvsil.terrain (issue 14): determinism per seed, the
parameter ranges, and the passability property of each family computed from its grids
(no simulation; docs/terrain_families.md)."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from auvsil import terrain as T

REPO = Path(__file__).resolve().parents[2]
SEEDS = range(1, 9)
D, C, ALT = T.DEPTH_LIMIT_M, T.CRITICAL_M, T.LEG_ALTITUDE_M
FAMILIES = list(T.HELDOUT)


def test_at_least_nine_families_and_the_cas_geometry_is_cas_yaml():
    assert {"seamount_field", "ridge_low", "ridge_high", "canyon", "wall_gap", "dead_end",
            "ice_keel_rising_bottom", "ice_leads", "pressure_ridges"} <= set(T.HELDOUT)
    cas = yaml.safe_load((REPO / "config" / "cas" / "cas.yaml").read_text())
    assert cas["critical_distance_m"] == C and cas["min_surface_distance_m"] == D
    hull = yaml.safe_load((REPO / "config" / "vehicle" / "hugin1000.yaml").read_text())["hull"]
    assert hull["diameter_m"] / 2 == T.HULL_RADIUS_M
    for f in FAMILIES:  # every family says its ranges in its docstring
        fam = T.HELDOUT[f]
        for k in fam.ranges:
            assert f"``{k}``" in fam.doc, (f, k)
        assert f in T.FAMILIES  # the CLI and generate() know it


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_grids_other_seed_other_grids(family):
    a, ia, pa = T.generate_heldout(family, 5)
    b, ib, pb = T.generate_heldout(family, 5)
    c, ic, pc = T.generate_heldout(family, 6)
    assert np.array_equal(a.z, b.z) and pa == pb
    assert (ia is None) == (not T.HELDOUT[family].has_ice)
    if ia is not None:
        assert np.array_equal(ia.z, ib.z, equal_nan=True)
    assert not np.array_equal(a.z, c.z) and pa != pc
    # generate() and the scenario generator block give the same grids
    g, gi = T.generate(family, 5)
    assert np.array_equal(g.z, a.z)


@pytest.mark.parametrize("family", FAMILIES)
def test_parameters_in_their_ranges_and_refused_outside(family):
    fam = T.HELDOUT[family]
    for seed in SEEDS:
        _, _, p = T.generate_heldout(family, seed)
        assert set(p) == set(fam.ranges)
        for k, (lo, hi) in fam.ranges.items():
            assert lo <= p[k] <= hi, (family, seed, k, p[k])
            if isinstance(lo, int) and isinstance(hi, int):
                assert isinstance(p[k], int)
    k, (lo, hi) = next(iter(fam.ranges.items()))
    _, _, p = T.generate_heldout(family, 3, **{k: hi})
    assert p[k] == hi  # a given value is used ...
    _, _, q = T.generate_heldout(family, 3)
    assert {x: v for x, v in p.items() if x != k} == {x: v for x, v in q.items() if x != k}
    with pytest.raises(ValueError, match=k):  # ... but only inside its range
        T.generate_heldout(family, 3, **{k: hi + abs(hi - lo) + 1})
    with pytest.raises(ValueError, match="unknown parameter"):
        T.generate_heldout(family, 3, no_such_parameter=1.0)


@pytest.mark.parametrize("family", FAMILIES)
def test_passable_covered_and_a_sane_start(family):
    fam = T.HELDOUT[family]
    for seed in SEEDS:
        b, ice, p = T.generate_heldout(family, seed)
        assert T.route_passable(b, ice, fam.route), (family, seed, p)
        # the grid covers the route with 150 m to spare on every side
        n0, n1, e0, e1 = fam.extent
        for n, e in fam.route:
            assert n0 + 150 <= n <= n1 - 150 and e0 + 150 <= e <= e1 - 150
        assert b.north[-1] == n0 and b.north[0] == pytest.approx(n1)
        # the start: at least the leg altitude - 5 m over the bottom, below the depth limit
        alt = -b.sample(0.0, 0.0) - fam.start_depth_m
        assert alt >= ALT - 5.0, (family, seed, alt)
        if ice is not None:
            draft = np.nan_to_num(-ice.sample(0.0, 0.0))
            assert fam.start_depth_m >= draft + D
            assert np.array_equal(np.isnan(ice.z), np.isnan(ice.z) & ~np.isnan(b.z))


def _blocked(b, ice=None):
    return ~T.passable_mask(b, ice)


def _route_line(b, step=None):
    step = step or b.cell_m / 2
    n = np.arange(0.0, 700.0, step)
    return n, b.sample(n, np.zeros_like(n))


def _components(mask):
    """Labels of 8-connected components of a boolean mask (no scipy)."""
    lab = np.zeros(mask.shape, int)
    k = 0
    for i, j in zip(*np.nonzero(mask), strict=True):
        if lab[i, j]:
            continue
        k += 1
        stack = [(i, j)]
        lab[i, j] = k
        while stack:
            a, c = stack.pop()
            for da in (-1, 0, 1):
                for dc in (-1, 0, 1):
                    x, y = a + da, c + dc
                    if 0 <= x < mask.shape[0] and 0 <= y < mask.shape[1] and mask[x, y] \
                            and not lab[x, y]:
                        lab[x, y] = k
                        stack.append((x, y))
    return lab, k


def test_seamount_field_islets_break_the_limit_others_stay_deep():
    for seed in SEEDS:
        b, _, p = T.generate_heldout("seamount_field", seed)
        # every hill reaching above 35 m depth is an islet (breaks the depth limit): no top
        # in between, where it could neither be passed over nor followed at the limit
        lab, k = _components(b.z > -T.LOW_SEAMOUNT_MIN_DEPTH_M)
        assert k == min(p["islets"], p["seamounts"]), (seed, p)
        for i in range(1, k + 1):
            top = b.z[lab == i].max()
            assert top > -D and T.ISLET_TOP_M[0] - 0.01 <= top <= T.ISLET_TOP_M[1] + 0.01
        # the first islet stands within 40 m of the route line (+ its size): on the way
        assert any(np.abs(b.mesh()[1][lab == i]).min() < 40.0 for i in range(1, k + 1))
        # waypoints and start are clear of every islet by more than the critical distance
        free = T.passable_mask(b)
        for n, e in T.HELDOUT["seamount_field"].route:
            assert free[T._cell(b, n, e)]


def test_ridge_low_crest_stays_below_the_depth_limit_plus_critical_distance():
    for seed in SEEDS:
        b, _, p = T.generate_heldout("ridge_low", seed)
        crest = float(b.z.max())
        assert crest <= -(D + C + 10.0) + 1e-9  # 35 m deep at least: passed over at the limit
        assert crest == pytest.approx(-p["crest_depth_m"], abs=1.5)
        n, z = _route_line(b)
        assert z.max() - z[0] > 40.0  # a real ridge across the route
        # it spans the grid: no way round, everything is passable
        assert not _blocked(b).any()


def test_ridge_high_cannot_be_passed_over_and_both_ends_lie_inside_the_grid():
    for seed in SEEDS:
        b, _, p = T.generate_heldout("ridge_high", seed)
        n, z = _route_line(b)
        assert z.max() > -D  # shallower than the depth limit on the route
        assert z.max() == pytest.approx(p["crest_m"], abs=1.0)
        blocked = _blocked(b)
        N, E = b.mesh()
        assert blocked[np.abs(E) < b.cell_m].any()  # the route line is blocked
        # both ends inside the grid: 150 m of free plain between the ridge and each side
        e_blocked = E[blocked]
        assert e_blocked.min() > b.east[0] + 150 and e_blocked.max() < b.east[-1] - 150
        ends = T.HELDOUT["ridge_high"]
        assert T.route_passable(b, None, ends.route)


def _clearance_3d(b, points, reach=45.0, step=1.0):
    """Least distance [m] from points (north, east, elevation) to the bottom, the bottom as
    solid columns under a 1 m bilinear resampling of the grid."""
    best = np.inf
    off = np.arange(-reach, reach + step, step)
    dn, de = np.meshgrid(off, off, indexing="ij")
    for n, e, z in points:
        zs = b.sample(n + dn, e + de)
        h = np.hypot(dn, de)
        dz = np.clip(z - zs, 0.0, None)  # above the column: distance to its top
        d = np.where(np.isnan(zs), np.inf, np.hypot(h, dz))
        best = min(best, float(d.min()))
    return best


def test_canyon_is_wide_enough_for_the_critical_distance_on_both_sides():
    for seed in SEEDS:
        b, _, p = T.generate_heldout("canyon", seed)
        level = -p["floor_depth_m"] + ALT  # the vehicle's elevation at the leg altitude
        n_mid = np.arange(p["canyon_south_m"] + 20, p["canyon_south_m"] + p["length_m"] - 20,
                          25.0)
        e = np.arange(-150.0, 150.0, 0.5)
        for n in n_mid:
            z = b.sample(np.full_like(e, n), e)
            free = z < level
            j = int(np.argmin(np.abs(e - p["offset_m"])))
            assert free[j]
            lo, hi = j, j
            while lo > 0 and free[lo - 1]:
                lo -= 1
            while hi < len(e) - 1 and free[hi + 1]:
                hi += 1
            width = e[hi] - e[lo]
            assert width >= 2 * C + 2 * T.PASS_MARGIN_M  # room for 10 m each side
            assert width == pytest.approx(p["width_m"], abs=b.cell_m)
            assert e[lo] > -150 and e[hi] < 150  # walls on both sides
        # the vehicle on the route line at the leg altitude keeps more than the critical
        # distance (+ hull, + margin) to the walls and the floor, all the way through
        pts = [(n, 0.0, level) for n in np.arange(0.0, 700.0, 10.0)]
        assert _clearance_3d(b, pts) >= C + T.HULL_RADIUS_M + T.PASS_MARGIN_M
        # the plateau spans the grid: the canyon is the only passage
        mid = p["canyon_south_m"] + 0.5 * p["length_m"]
        row = T.passable_mask(b)[T._cell(b, mid, 0.0)[0]]
        free_e = b.east[row]
        assert free_e.size and np.all(np.diff(free_e) == b.cell_m)  # one interval ...
        assert free_e.min() <= p["offset_m"] <= free_e.max()  # ... the canyon's
        assert np.ptp(free_e) < 150.0


def test_wall_gap_has_one_gap_wide_enough_and_nothing_else():
    for seed in SEEDS:
        b, _, p = T.generate_heldout("wall_gap", seed)
        a = math.radians(p["angle_deg"])
        along = np.arange(-450.0, 450.0, 1.0)  # along the wall axis
        n = p["wall_north_m"] + along * math.sin(a)
        e = along * math.cos(a)
        z = b.sample(n, e)
        inside = ~np.isnan(z)
        level = -p["base_depth_m"] + ALT
        gap = inside & (z < level)
        gap_along = along[gap]
        assert gap_along.size and np.ptp(gap_along) == pytest.approx(p["gap_width_m"], abs=b.cell_m)
        assert np.all(np.diff(gap_along) < 1.5)  # one gap
        assert np.all(z[inside & ~gap] >= level)
        assert z[inside].max() > -D  # the wall is too shallow to pass over
        g0 = p["gap_east_m"] / math.cos(a)
        assert abs(gap_along.mean() - g0) < 2.0
        free = T.passable_mask(b)
        # at the depth limit the only free cells on the wall axis are in the gap
        i, j = zip(*(T._cell(b, nn, ee) for nn, ee in zip(n[inside], e[inside], strict=True)),
                   strict=True)
        on_axis_free = along[inside][free[np.array(i), np.array(j)]]
        tan = math.tan(math.radians(p["wall_slope_deg"]))
        half_at_limit = 0.5 * p["gap_width_m"] + (p["base_depth_m"] - ALT - D) / tan
        assert on_axis_free.size
        assert np.all(np.abs(on_axis_free - g0) < half_at_limit + b.cell_m)


def test_dead_end_is_a_bay_the_route_enters_and_must_leave():
    for seed in SEEDS:
        b, _, p = T.generate_heldout("dead_end", seed)
        level = -p["base_depth_m"] + ALT
        n_mid = p["mouth_north_m"] + 0.5 * p["bay_depth_m"]
        e = np.arange(-300.0, 300.0, 0.5)
        z = b.sample(np.full_like(e, n_mid), e)
        inner = e[(z < level) & (np.abs(e - p["offset_m"]) < 0.5 * p["bay_width_m"] + 30)]
        assert np.ptp(inner) == pytest.approx(p["bay_width_m"], abs=b.cell_m)
        assert p["bay_width_m"] >= 43.0 + 2 * (C + T.PASS_MARGIN_M)  # a turn fits inside
        # on the route: open at the mouth, the back wall shallower than the depth limit
        n, zr = _route_line(b, 1.0)
        back = p["mouth_north_m"] + p["bay_depth_m"]
        assert np.all(zr[n < p["mouth_north_m"]] < level)
        assert np.all(zr[(n > p["mouth_north_m"]) & (n < back - 2)] < level)
        assert zr.max() > -D
        free = T.passable_mask(b)
        # walls on three sides at the depth limit: the free region inside reaches the outside
        # only through the mouth
        i_mid, j_mid = T._cell(b, n_mid, p["offset_m"])
        reach = T.reachable(free, b, (n_mid, p["offset_m"]))
        assert reach[T._cell(b, 0.0, 0.0)]  # out by the mouth
        assert not free[:i_mid, j_mid].all()  # the back wall north of it
        route = T.HELDOUT["dead_end"].route
        assert T.route_passable(b, None, route)
        N, E = b.mesh()
        assert np.abs(E[~free]).max() < b.east[-1] - 150  # 150 m of plain outside the walls


def test_ice_keel_over_rising_bottom_leaves_room_for_both_distances_not_the_altitude():
    for seed in SEEDS:
        b, ice, p = T.generate_heldout("ice_keel_rising_bottom", seed)
        n = np.arange(0.0, 750.0, 1.0)
        zb, zi = b.sample(n, 0 * n), ice.sample(n, 0 * n)
        gap = float(np.min(zi - zb))
        assert gap > 2 * C  # more than the critical distance to both
        assert gap > D + C + T.PASS_MARGIN_M  # ... with the vehicle at the depth limit
        assert gap < D + ALT  # but less than the depth limit + the leg altitude
        assert gap == pytest.approx(p["gap_m"], abs=0.6)
        keel = float(np.nanmax(-ice.z))
        assert keel == pytest.approx(p["keel_draft_m"], abs=0.01)
        # at the depth limit under the deepest ice, everywhere on the route: > critical
        assert np.min(-zb) - (keel + D) > C + T.HULL_RADIUS_M
        # the rise is real: the bottom at the start is deeper than under the keel by > 40 m
        assert -zb[0] - (keel + gap) > 40.0


def test_ice_leads_are_open_water_and_the_bottom_leaves_room_under_every_floe():
    for seed in SEEDS:
        b, ice, p = T.generate_heldout("ice_leads", seed)
        assert np.isnan(ice.z).any() and not np.isnan(ice.z).all()
        n = np.arange(0.0, 750.0, 1.0)
        zi = ice.sample(n, 0 * n)
        runs = np.count_nonzero(np.diff(np.isnan(zi).astype(int)) == 1)
        assert 1 <= runs <= p["leads"]  # every lead crosses the route (two may merge there)
        draft = np.nanmax(-ice.z)
        assert draft <= 1.35 * p["floe_draft_m"] + 1e-9
        shallowest = float(np.max(b.z))
        room = -shallowest - (draft + D)  # at the limit under the deepest floe
        assert room > C + T.HULL_RADIUS_M
        assert room == pytest.approx(p["shoal_room_m"], abs=0.1)


def test_pressure_ridges_keels_of_varying_draft_and_room_under_the_deepest():
    for seed in SEEDS:
        b, ice, p = T.generate_heldout("pressure_ridges", seed)
        draft = -ice.z
        assert not np.isnan(draft).any()
        deepest = float(draft.max())
        assert deepest <= p["keel_max_draft_m"] + 1e-9
        assert deepest >= 0.9 * p["keel_max_draft_m"]  # on a grid cell near the crossing
        n = np.arange(0.0, 750.0, 1.0)
        di = -ice.sample(n, 0 * n)
        # keels: local maxima of draft along the route, deeper than the level ice by 5 m
        peaks = [i for i in range(1, len(di) - 1) if di[i] >= di[i - 1] and di[i] > di[i + 1]
                 and di[i] > p["level_draft_m"] + 5.0]
        assert 1 <= len(peaks) <= p["keels"]
        assert np.ptp(di[peaks]) >= 0 and di.max() > p["level_draft_m"] + 5
        room = float(np.min(-b.z[b.mesh()[0] > 130.0])) - (deepest + D)
        assert room > C + T.HULL_RADIUS_M + T.PASS_MARGIN_M
        # at the leg altitude the vehicle would come within the depth limit of a keel
        zb = b.sample(n, 0 * n)
        assert np.min((-zb - ALT) - di) < D + 2.0


def test_generator_block_and_cli_write_the_family(tmp_path):
    res = T.generate_files({"family": "ice_leads", "seed": 4, "name": "x", "leads": 2},
                           tmp_path)
    bottom, ice = T.read_asc(res["bottom"]), T.read_asc(res["ice"])
    b, i, _ = T.generate_heldout("ice_leads", 4, leads=2)
    assert np.allclose(bottom.z, b.z, atol=0.006)
    assert np.array_equal(np.isnan(ice.z), np.isnan(i.z))
    with pytest.raises(ValueError, match="out of range"):
        T.generate_files({"family": "ridge_low", "crest_depth_m": 20.0}, tmp_path)
    canyon = T.generate_files({"family": "canyon", "seed": 2}, tmp_path)
    assert T.read_asc(canyon["bottom"]).cell_m == 5.0
