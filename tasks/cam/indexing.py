"""Task ``cam_indexing``: Brescia indexing cam with motor, reducer backlash and elastic
members (fig. 3-4, eq. 14-15, Table I). Runs ``n_cycles`` index cycles (one cam
revolution each) from rest in mid-dwell and reports the last cycle: platform acceleration
peaks, backlash impacts, motor speed dip, dwell positioning error, energy balance."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import model_validator

from tasks.cam.indexing_model import IndexingPhysics, post, simulate_indexing
from tasks.cam.outputs import CAM_INDEXING_OUTPUTS
from tasks.cam.profiles import IndexingLaw
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series

DEG = math.pi / 180.0


class CamIndexingParams(Params):
    """Indexing cam of fig. 4 driven by an inverter-fed induction motor."""

    motor_speed_rpm: float = P(1500.0, "rpm", "synchronous motor speed set by the open-loop "
                               "inverter (chosen: 4-pole motor at 50 Hz)", gt=10.0, le=6000.0)
    k1: float = P(6.5e5, "N m/rad", "input-shaft/reducer stiffness k1 (Table I)", gt=0.0,
                  le=1e10)
    k2: float = P(3.5e7, "N m/rad", "follower/output-shaft stiffness k2 (Table I)", gt=0.0,
                  le=1e12)
    c1: float = P(2000.0, "N m s/rad", "input-shaft damping c1 (Table I)", ge=0.0, le=1e8)
    c2: float = P(70000.0, "N m s/rad", "output damping c2 (Table I)", ge=0.0, le=1e9)
    tau: float = P(1.0 / 124.0, "1", "reducer ratio tau (Table I)", gt=1e-4, le=1.0)
    J_t: float = P(14500.0, "kg m^2", "platform (table) inertia J_t (Table I)", gt=0.0,
                   le=1e7)
    added_inertia: float = P(0.0, "kg m^2", "extra inertial load on the platform (sweeps)",
                             ge=0.0, le=1e7)
    J_f: float = P(92.0, "kg m^2", "follower/output inertia J_f (Table I)", ge=0.0, le=1e6)
    J_c: float = P(7.6, "kg m^2", "cam inertia J_c (Table I)", gt=0.0, le=1e6)
    J_m: float = P(0.3, "kg m^2", "motor rotor + reducer input inertia (not in Table I; "
                   "chosen for a 30 kW 4-pole motor)", gt=1e-5, le=100.0)
    g1_deg: float = P(0.8, "deg", "reducer backlash g1 at the cam shaft (sec. 6.1: 0.8 deg)",
                      ge=0.0, le=10.0)
    g2_deg: float = P(0.0, "deg", "table coupling clearance g2 (sec. 6.1: ~0)", ge=0.0,
                      le=10.0)
    law: Literal["modified_sine", "cycloidal"] = P("modified_sine", "", "indexing law "
                                                   "beta(alpha) (chosen: modified sine)")
    index_angle_in_deg: float = P(120.0, "deg", "cam rotation of one index (chosen)",
                                  gt=10.0, lt=360.0)
    stations: int = P(8, "1", "table stations; output index angle 360/stations deg (chosen)",
                      ge=2, le=72)
    motor: Literal["induction", "ideal_speed"] = P("induction", "", "motor model: Kloss "
                                                   "characteristic T_m(gamma') or imposed speed")
    T_break: float = P(450.0, "N m", "motor breakdown torque (chosen: 30 kW 4-pole, 2.4x "
                       "rated torque)", gt=0.0, le=1e5)
    slip_break_rpm: float = P(150.0, "rpm", "slip speed at breakdown torque, constant under "
                              "V/f control (chosen: 10 % of 1500 rpm)", gt=0.1, le=3000.0)
    T_friction: float = P(500.0, "N m", "table bearing Coulomb friction torque (chosen)",
                          ge=0.0, le=1e6)
    omega_reg: float = P(1e-3, "rad/s", "friction tanh regularisation speed", gt=1e-8, le=1.0)
    n_cycles: int = P(2, "1", "index cycles simulated; outputs over the last", ge=1, le=50)
    rtol: float = P(1e-8, "1", "relative tolerance of solve_ivp (RK45)", ge=1e-12, le=1e-3)
    sample_rate: float = P(1000.0, "Hz", "output sampling rate", ge=10.0, le=1e6)

    @model_validator(mode="after")
    def _check(self) -> CamIndexingParams:
        if self.motor == "induction" and self.slip_break_rpm >= self.motor_speed_rpm:
            raise ValueError("slip_break_rpm must be below motor_speed_rpm")
        return self

    def physics(self) -> IndexingPhysics:
        rpm = 2.0 * math.pi / 60.0
        return IndexingPhysics(
            k1=self.k1, k2=self.k2, c1=self.c1, c2=self.c2, tau=self.tau,
            J_t=self.J_t + self.added_inertia, J_f=self.J_f, J_c=self.J_c, J_m=self.J_m,
            g1=self.g1_deg * DEG, g2=self.g2_deg * DEG,
            law=IndexingLaw(self.index_angle_in_deg * DEG, 2.0 * math.pi / self.stations,
                            self.law),
            motor=self.motor, omega_sync=self.motor_speed_rpm * rpm, T_break=self.T_break,
            slip_break=self.slip_break_rpm * rpm, T_friction=self.T_friction,
            omega_reg=self.omega_reg)


def run(p: CamIndexingParams, ctx: RunContext = RunContext()) -> CaseResult:
    """Simulate the indexing drive (see module doc)."""
    ph = p.physics()
    w_cam = ph.tau * ph.omega_sync
    T_cycle = 2.0 * math.pi / w_cam
    sim = simulate_indexing(ph, p.n_cycles * T_cycle, p.sample_rate, p.rtol)
    if sim.t.size < 2:
        return CaseResult.failure(sim.message or "no samples", "failed")
    d = post(ph, sim)
    t = sim.t
    t0 = t[-1] - T_cycle
    m = t >= t0
    a_in = ph.law.index_angle_in
    phase = np.mod(sim.z[2], 2.0 * math.pi)
    dwell = m & (phase > a_in)
    imp = [(ti, w, v) for ti, w, v in sim.impacts if ti >= t0]
    imp1 = [v for _, w, v in imp if w == 1]
    res = CaseResult(status=sim.status, message=sim.message or
                     f"{len(sim.impacts)} backlash contacts, {sim.nfev} rhs evaluations",
                     nfev=sim.nfev, iterations=len(sim.impacts),
                     residual=abs(sim.energy_error))
    res.add("cycle_time", T_cycle, "s")
    res.add("index_time", a_in / w_cam, "s")
    res.add("peak_platform_acc", float(np.abs(d["phi_dd"][m]).max()), "rad/s^2")
    res.add("max_platform_acc", float(d["phi_dd"][m].max()), "rad/s^2")
    res.add("min_platform_acc", float(d["phi_dd"][m].min()), "rad/s^2")
    res.add("peak_kinematic_acc", float(np.abs(d["beta_dd_kin"][m]).max()), "rad/s^2")
    res.add("max_platform_speed", float(sim.z[5][m].max()), "rad/s")
    res.add("min_motor_speed", float(sim.z[1][m].min()), "rad/s")
    res.add("max_motor_speed", float(sim.z[1][m].max()), "rad/s")
    slip = np.abs(ph.omega_sync - sim.z[1][m]) / ph.slip_break
    res.add("max_slip_ratio", float(slip.max()) if p.motor == "induction" else 0.0, "1")
    res.add("motor_pull_out", bool(p.motor == "induction" and slip.max() > 1.0), "")
    res.add("max_motor_torque", float(d["T_m"][m].max()), "N m")
    res.add("min_motor_torque", float(d["T_m"][m].min()), "N m")
    res.add("max_M1", float(np.abs(d["M1"][m]).max()), "N m")
    res.add("max_M2", float(np.abs(d["M2"][m]).max()), "N m")
    res.add("backlash_impacts", len(imp1), "1")
    res.add("backlash_crossed", bool(imp1), "")   # the reducer dead band g1 is traversed
    res.add("max_backlash_impact_speed", float(max(imp1)) if imp1 else 0.0, "rad/s")
    res.add("dwell_position_error",
            float(np.abs(d["x2"][dwell]).max()) if dwell.any() else float("nan"), "rad")
    res.add("energy_balance_error", sim.energy_error / sim.energy_scale, "1")
    res.series["platform/angle"] = Series(t, np.c_[sim.z[4], d["beta"]], "rad",
                                          labels=("phi", "beta"))
    res.series["platform/acceleration"] = Series(t, np.c_[d["phi_dd"], d["beta_dd_kin"]],
                                                 "rad/s^2", labels=("phi''", "beta''w^2"))
    res.series["platform/speed"] = Series(t, sim.z[5], "rad/s")
    res.series["cam/backlash_x1"] = Series(t, d["x1"], "rad")
    res.series["cam/torques"] = Series(t, np.c_[d["M1"], d["M2"]], "N m", labels=("M1", "M2"))
    res.series["motor/speed"] = Series(t, sim.z[1], "rad/s")
    res.series["motor/torque"] = Series(t, d["T_m"], "N m")
    return res


TASK = TaskSpec(name="cam_indexing", version="3", params=CamIndexingParams, run=run,
                doc="Brescia indexing cam with backlash and motor (fig. 4, eq. 14-15)",
                outputs=CAM_INDEXING_OUTPUTS)
