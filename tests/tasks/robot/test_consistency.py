"""The paper against its own equations (eq. 15 scaling, beam stiffness bound), tube sections,
and the guard that our optimisation is not steered by the paper's optimum values."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from tasks.registry import get
from tasks.robot import consistency as cons
from tasks.robot import hic as hicm
from tasks.robot.kinematics import compliance, forward, second_moment, springs
from tasks.robot.objectives import evaluate
from tasks.robot.params import RobotParams
from tests.confread import task_overrides

CONF = Path(__file__).resolve().parents[3] / "conf"
L_OPT = np.array(cons.TABLE_I_OPT["L"])
A_OPT = np.array(cons.TABLE_I_OPT["A"])


def test_eq15_scaling_equals_two_direct_evaluations() -> None:
    """The ratio form reproduces eq. 15 evaluated at both designs (C and E cancel)."""
    K1, K2, M1, M2, Mo, v1, v2 = 3.2e6, 1.1e6, 11.97, 5.48, 4.4, 0.76, 0.93
    s = cons.eq15_scaled(hicm.hic(K1, M1, Mo, v1), K2 / K1, M1, M2, Mo, v2 / v1)
    assert s.hic == pytest.approx(hicm.hic(K2, M2, Mo, v2), rel=1e-13)


def test_eq15_scaling_closed_form_of_the_paper() -> None:
    """Closed form from Tables I-II: K ~ A4^2/L4^3 (solid), v ~ R, M_oper = 4.4 kg."""
    a4, l4 = 8.42 / 12.57, 227.0 / 202.0
    k = (a4**2 / l4**3) ** 0.75
    m = (5.48 * (11.97 + 4.4) / (11.97 * (5.48 + 4.4))) ** 1.75
    v = (739.2 / 599.1) ** 2.5
    s = cons.paper_hic_scaled(4.4, "bending", "motor_speed")
    assert (s.k_factor, s.m_factor, s.v_factor) == pytest.approx((k, m, v), rel=1e-12)
    assert s.hic == pytest.approx(7246.0 * k * m * v, rel=1e-12)
    assert s.hic == pytest.approx(3185.4, abs=0.1)  # issue 13: "at least 3185"


def test_eq15_infimum_over_readings() -> None:
    """The mass factor falls with M_oper towards (M'/M)^(7/4); the lowest reading is the
    bending cover with an unchanged speed, and even that is far above 12.67 and 100."""
    hs = [cons.paper_hic_scaled(mo).hic for mo in (0.5, 4.4, 50.0, 5e3, np.inf)]
    assert all(a > b for a, b in zip(hs, hs[1:], strict=False))
    low = cons.paper_hic_scaled_min()
    assert low.m_factor == pytest.approx((5.48 / 11.97) ** 1.75, rel=1e-12)
    assert low.v_factor == 1.0 and low.k_factor == cons.paper_hic_scaled(4.4).k_factor
    assert low.hic == pytest.approx(7246.0 * (8.42**2 * 202**3 / (12.57**2 * 227**3)) ** 0.75
                                    * (5.48 / 11.97) ** 1.75, rel=1e-12)
    assert low.hic > 100.0 > cons.TABLE_II_OPT["hic"]
    assert low.hic / cons.TABLE_II_OPT["hic"] > 60.0
    with pytest.raises(ValueError, match="speed_law"):
        cons.paper_hic_scaled(4.4, speed_law="slow")


def test_tube_second_moment_closed_form_and_bounds() -> None:
    d_o, t = 0.0094, 0.0005
    A = np.pi * (d_o**2 - (d_o - 2 * t) ** 2) / 4
    I_exact = np.pi * (d_o**4 - (d_o - 2 * t) ** 4) / 64
    I, dI = second_moment(np.array([A]), t)
    assert I[0] == pytest.approx(I_exact, rel=1e-12)
    h = 1e-6 * A
    fd = (second_moment(np.array([A + h]), t)[0] - second_moment(np.array([A - h]), t)[0]) / (2 * h)
    assert dI[0] == pytest.approx(fd[0], rel=1e-6)
    # a tube of given area is stiffer than the solid rod; thinner wall, stiffer still;
    # an area too small for the wall is a rod (continuous at A = pi t^2)
    assert second_moment(A_OPT, 0.5e-3)[0].min() > 0 and np.all(
        second_moment(A_OPT, 0.5e-3)[0] > second_moment(A_OPT)[0])
    assert np.all(second_moment(A_OPT, 0.2e-3)[0] > second_moment(A_OPT, 0.5e-3)[0])
    a0 = np.pi * t**2
    assert second_moment(np.array([a0 * (1 + 1e-9)]), t)[0][0] == pytest.approx(
        second_moment(np.array([a0]))[0][0], rel=1e-6)


def test_series_model_never_stiffer_than_one_link() -> None:
    """C = sum of PSD spring terms: the compliance with all springs dominates the one with
    only link 3's bending spring, whatever the posture."""
    rng = np.random.default_rng(11)
    q = rng.uniform(-2, 2, (20, 4))
    pose = forward(q, L_OPT)
    sp = springs(L_OPT, A_OPT, np.full(4, 69e9), np.full(4, 1e9), 0.5e-3)
    C = compliance(pose, sp)
    j3 = pose.jac_theta()[:, :, 2]
    C3 = np.einsum("ni,nj->nij", j3, j3) * sp.inv_kT[2]
    assert np.all(np.linalg.eigvalsh(C - C3) > -1e-15)


def test_beam_stiffness_bound_of_the_paper_optimum() -> None:
    """Link 3 of the Table I optimum alone, as a cantilever under the sec. 4 force of 10 N,
    bends more than any Table II displacement even as a 0.5 mm-wall tube; the whole arm with
    rigid actuators does too, over our workspace."""
    d_solid = cons.cantilever_deflection(10.0, L_OPT, A_OPT, 69e9)
    d_tube = cons.cantilever_deflection(10.0, L_OPT, A_OPT, 69e9, 0.5e-3)
    assert int(np.argmax(d_solid)) == 2
    assert d_solid[2] == pytest.approx(10 * 0.22**3 * 4 * np.pi / (3 * 69e9 * 0.14e-4**2),
                                       rel=1e-12)
    assert np.all(d_tube < d_solid)
    worst_paper = max(cons.TABLE_II_OPT[k] for k in ("dS_x", "dS_y", "dS_z"))
    assert d_tube.max() > 5.0 * worst_paper
    p = RobotParams(mode="evaluate", L_init=tuple(L_OPT), A_init=tuple(A_OPT),
                    k_motor=(1e9,) * 4, wall=0.5e-3)
    e = evaluate(p.x_init(), p.model(), grad=False)
    for ax in "xyz":
        assert e.info[f"dS_{ax}"] > 10.0 * cons.TABLE_II_OPT[f"dS_{ax}"]


def test_tube_gradients_match_finite_differences() -> None:
    p = RobotParams(mode="evaluate", wall=1e-3)
    m = p.model()
    x = np.r_[0.3, 0.25, 0.15, 0.18, 8e-4, 3e-4, 2e-4, 1e-4]
    e = evaluate(x, m)
    for j in range(8):
        h = 1e-6 * x[j]
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        fd = (evaluate(xp, m, grad=False).f - evaluate(xm, m, grad=False).f) / (2 * h)
        assert np.allclose(e.df[:, j], fd, rtol=1e-5, atol=1e-6 * np.abs(e.df).max())


def test_paper_check_mode_reports_the_checks() -> None:
    r = get("robot_design").run(RobotParams(mode="paper_check", wall=0.5e-3))
    s = r.scalars
    assert r.status == "ok"
    assert s["hic_eq15_scaled"] == pytest.approx(cons.paper_hic_scaled(4.4).hic, rel=1e-14)
    assert s["hic_eq15_scaled_min"] == pytest.approx(cons.paper_hic_scaled_min().hic)
    assert s["cantilever_link_solid"] == 3 and r.units["cantilever_max_tube"] == "m"
    assert s["cantilever_max_tube"] < s["cantilever_max_solid"]


def test_no_target_or_bound_is_a_paper_optimum_value() -> None:
    """Guard against steering (issue 13): every target, bound and limit of the default
    optimisation differs by more than 5 % from every number of the paper's optimum
    (Table I optimum row, Table II optimum column), and the weights are all equal."""
    p = RobotParams.from_mapping(task_overrides("robot_design"))
    assert p == RobotParams()
    targets = {"R_human": p.R_human, "M_desired": p.M_desired, "L_min": p.L_min,
               "L_max": p.L_max, "A_min": p.A_min, "A_max": p.A_max,
               "dS_design": p.dS_design, "t_straight": p.t_straight,
               "HIC_design": p.HIC_design, "HIC_max": p.HIC_max, "v_max": p.v_max}
    paper = cons.paper_optimum_values()
    for name, v in targets.items():
        for ref in paper:
            assert abs(v - ref) > 0.05 * abs(ref), f"{name} = {v} is the paper's {ref}"
    assert len(set(p.weights)) == 1
    # the headline study runs the optimum with these defaults (no target overridden)
    study = yaml.safe_load((CONF / "study" / "robot_design_paper.yaml").read_text())
    opt = [c for c in study["cases"] if c.get("mode") == "scalarized"]
    assert opt and all(set(c) <= {"label", "mode"} for c in opt)
    assert not study.get("params")


def test_every_paper_row_has_kind_source_and_honest_tolerance() -> None:
    for path in sorted((CONF / "study").glob("robot_*.yaml")):
        for row in yaml.safe_load(path.read_text()).get("paper") or []:
            assert row.get("kind") in ("prediction", "calibrated", "by_construction",
                                       "qualitative"), row
            assert row.get("source"), row
            if row["kind"] in ("prediction", "qualitative"):
                assert row.get("atol") is None, row
                assert row.get("rtol") is None or row["rtol"] <= 0.25, row
            if row["kind"] == "calibrated":
                assert "knob" in row.get("note", ""), row
