"""The 8-step identification procedure of section 5, run on :class:`Measurements` only.

Step 1 settings (epsilon, N = 1 dof model of fig. 7, the parameter list); step 2 split the
lumped parameters into measurable and non-measurable ones; step 3 measure (weighing,
static load-deflection, free decay -> log decrement eq. 4-5, harmonic sweep -> half-power
eq. 6-7); step 4 compute the non-measurable ones (eq. 2 with the viscosity of eq. 9-10,
eq. 3, literature/handbook values); step 5 simulate r_s; step 6 the measured record r_d;
step 7 the calibration error Delta (eq. 11, w_i = 1/N) against epsilon; step 8 if
Delta > epsilon, tune the non-measurable parameters by bounded least squares
(scipy.optimize.least_squares, the role CONSTR had in the paper) and report Delta,
identifiability (Jacobian condition number, correlations, standard errors) and the
validation error at a second speed.

This module imports no hidden value: its only input is a Measurements object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import linregress

from tasks.cam import damping as dmp
from tasks.cam.measurements import Measurements, Record
from tasks.cam.profiles import CircularArcCam
from tasks.cam.record_model import simulate_record

# order in which non-measurable (then measured) parameters are freed for tuning
TUNABLE = ("k_c", "c_c", "mu_guide", "c_rfs", "k_s", "k_T")
MEASURABLE = ("m_f", "m_r", "m_s", "k_s", "spring_preload", "k_T", "J_c", "c_T", "c_rfs")
NON_MEASURABLE = ("k_c", "c_c", "mu_guide")


@dataclass(frozen=True)
class Settings:
    """Engineer's choices for the procedure (SI)."""

    n_tuned: int = 2
    epsilon: float = 0.2           # m/s^2, acceptable rms calibration error (paper)
    noise_margin: float = 1.2      # epsilon_eff = max(epsilon, margin * noise rms)
    k_c_literature: float = 1.0e7  # N/m, starting value for the contact stiffness
    mu_handbook: float = 0.05      # 1, starting value for the guide friction
    film_thickness: float = 6e-6   # m, assumed oil film t_f in eq. 2
    oil_pressure_MPa: float = 300.0  # MPa, mean contact pressure assumed in eq. 3
    bound_factor: float = 5.0      # tuned values kept within [x0/f, x0*f]
    rtol: float = 1e-6            # model runs inside the procedure
    max_nfev: int = 60
    xtol: float = 1e-6             # least_squares step tolerance (log-parameters)
    fd_step: float = 1e-3          # forward-difference step of the Jacobian (log-parameters)
    restarts: int = 2              # extra least-squares starts if Delta stays above epsilon
    restart_step: float = 0.25     # their offset in log-parameters (about +-28 %)
    ftol: float = 1e-6             # least_squares relative cost-reduction tolerance
    cond_max: float = 1e4          # identifiable if cond(J) <= cond_max ...
    rel_change_max: float = 0.05   # ... and a 5 % change of each raises Delta_rms by >= 10 %


@dataclass
class Report:
    """Everything the procedure found (values SI)."""

    measured: dict[str, float]
    estimates: dict[str, float]
    initial: dict[str, float]
    final: dict[str, float]
    tuned_names: tuple[str, ...]
    delta_initial: float
    delta_final: float
    epsilon_eff: float
    noise_rms: float
    tuned: bool
    accepted: bool
    delta_validation: float
    condition_number: float = float("nan")
    rel_std: dict[str, float] = field(default_factory=dict)
    misfit_change: dict[str, float] = field(default_factory=dict)
    correlation: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    identifiable: bool = True
    non_identifiable: tuple[str, ...] = ()
    history_delta: list[float] = field(default_factory=list)
    history_params: list[list[float]] = field(default_factory=list)
    nfev: int = 0
    optimizer_status: int = 0
    optimizer_message: str = ""
    t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    a_measured: np.ndarray = field(default_factory=lambda: np.zeros(0))
    a_initial: np.ndarray = field(default_factory=lambda: np.zeros(0))
    a_final: np.ndarray = field(default_factory=lambda: np.zeros(0))


def measure_parameters(ms: Measurements) -> tuple[dict[str, float], dict[str, float]]:
    """Step 3: measurable lumped parameters from the virtual experiments. Returns the
    values used by the model and the alternative estimates kept for the report."""
    est: dict[str, float] = {}
    m_f, m_r, m_s = ms.m_f_reading, ms.m_r_reading, ms.m_s_reading
    m = m_f + m_r + m_s
    k_s = 1.0 / linregress(ms.spring_loads, ms.spring_deflections).slope
    k_T = 1.0 / linregress(ms.shaft_torques, ms.shaft_twists).slope
    # camshaft torsion: free decay -> omega_d, lambda -> J_c = k_T / omega_n^2, c_T (eq. 5)
    floor_T = float(np.std(ms.torsion_decay_x[-len(ms.torsion_decay_x) // 10:]))
    lam_T, wd_T, _ = dmp.log_decrement_fit(ms.torsion_decay_t, ms.torsion_decay_x, floor_T)
    c_ex, zeta_T, wn_T = dmp.log_decrement_exact(lam_T, 1.0, wd_T)
    J_c = k_T / wn_T ** 2
    c_T_logdec = dmp.log_decrement_c(lam_T, J_c, wn_T)                # eq. 5
    w1, wpk, w2 = dmp.half_power_points(ms.torsion_sweep_w, ms.torsion_sweep_amp)
    c_T_half = dmp.half_power_viscous(w1, w2, wpk, k_T, J_c)            # eq. 7
    est.update(c_T_logdec=c_T_logdec, c_T_half_power=c_T_half,
               loss_factor_half_power=dmp.half_power_hysteretic(w1, w2, wpk),  # eq. 6
               torsion_zeta=zeta_T)
    # follower on its spring (heavily damped): exact log-decrement relations; eq. 5 kept
    floor_s = float(np.std(ms.spring_decay_x[-len(ms.spring_decay_x) // 10:]))
    try:   # heavily damped: only 2-3 extremes; accept a lower SNR if need be
        lam_s, wd_s, n_ext = dmp.log_decrement_fit(ms.spring_decay_t, ms.spring_decay_x,
                                                   floor_s, min_snr=4.0)
    except ValueError:
        lam_s, wd_s, n_ext = dmp.log_decrement_fit(ms.spring_decay_t, ms.spring_decay_x,
                                                   floor_s, min_snr=2.0)
    _, zeta_s, _ = dmp.log_decrement_exact(lam_s, m, wd_s)
    c_rfs = 2.0 * zeta_s * math.sqrt(k_s * m)   # zeta from lambda, omega_n from k_s and m
    est.update(c_rfs_eq5=dmp.log_decrement_c(lam_s, m, math.sqrt(k_s / m)),
               spring_zeta=zeta_s, spring_extremes=float(n_ext))
    values = {"m_f": m_f, "m_r": m_r, "m_s": m_s, "k_s": k_s,
              "spring_preload": ms.preload_reading, "k_T": k_T, "J_c": J_c,
              "c_T": 0.5 * (c_T_logdec + c_T_half), "c_rfs": c_rfs}
    return values, est


def compute_non_measurable(ms: Measurements, values: dict[str, float], st: Settings
                           ) -> tuple[dict[str, float], dict[str, float]]:
    """Step 4: c_c from the squeeze film (eq. 2) with the oil viscosity of eq. 9-10;
    eq. 3 as a cross-check; k_c and mu from literature/handbook."""
    d = ms.design
    E = dmp.engler_degree(ms.t_oil, ms.t_water)
    eta = dmp.ubbelohde_viscosity(d.oil_density, E)
    c_eq2 = dmp.squeeze_film_damping(eta, d.cam_width, d.roller_radius, d.nose_radius,
                                     st.film_thickness)
    m = values["m_f"] + values["m_r"] + values["m_s"]
    c_eq3 = dmp.empirical_joint_damping(st.oil_pressure_MPa, m, st.k_c_literature)
    out = {"k_c": st.k_c_literature, "c_c": c_eq2, "mu_guide": st.mu_handbook}
    return out, {"engler_degree": E, "oil_viscosity": eta, "c_c_eq2": c_eq2,
                 "c_c_eq3": c_eq3}


def ringing_frequency(ms: Measurements, rec: Record, accel: np.ndarray, f_guess: float
                      ) -> float:
    """Dominant frequency (Hz) of the follower vibration in a record: FFT (Hann window,
    8x zero padding, parabolic peak) of the acceleration minus the rigid-follower
    acceleration s''(theta) Omega^2 of the cam drawing, in [f_guess/2, 2 f_guess]."""
    d = ms.design
    cam = CircularArcCam(d.base_radius, d.lift, d.nose_radius, d.flank_radius,
                         d.roller_radius)
    Om = rec.speed_rpm * 2.0 * math.pi / 60.0
    n = min(accel.size, rec.t.size)
    r = accel[:n] - cam.lift_array(rec.theta0 + Om * rec.t[:n])[2] * Om ** 2
    nfft = 8 * int(2 ** math.ceil(math.log2(n)))
    F = np.abs(np.fft.rfft(r * np.hanning(n), nfft))
    f = np.fft.rfftfreq(nfft, rec.t[1] - rec.t[0])
    band = np.flatnonzero((f > 0.5 * f_guess) & (f < 2.0 * f_guess))
    i = band[int(np.argmax(F[band]))]
    a, b, c = F[i - 1], F[i], F[i + 1]
    shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
    return float(f[i] + shift * (f[1] - f[0]))


def match_contact_frequency(ms: Measurements, values: dict[str, float], st: Settings,
                            iterations: int = 4) -> tuple[float, list[float]]:
    """Start value of k_c for step 8: scale k_c by (f_measured/f_model)^2 until the
    dominant vibration frequency of the model record matches the measured one (the
    coupled contact/torsion mode, so coupling is accounted for). Returns k_c and the
    frequency ratios seen."""
    rec = ms.test
    m = values["m_f"] + values["m_r"] + values["m_s"]
    v = dict(values)
    f_guess = math.sqrt(v["k_c"] / m) / (2.0 * math.pi)
    f_meas = ringing_frequency(ms, rec, rec.accel, f_guess)
    ratios = []
    for _ in range(iterations):
        a, _, status = _simulate(v, ms, rec, st)
        if status != "ok":
            break
        q = f_meas / ringing_frequency(ms, rec, a, f_guess)
        ratios.append(q)
        v["k_c"] *= q * q
        if abs(q - 1.0) < 1e-3:
            break
    return v["k_c"], ratios


def _simulate(values: dict[str, float], ms: Measurements, rec: Record, st: Settings):
    rate = 1.0 / (rec.t[1] - rec.t[0])
    t, a, _, status = simulate_record(values, ms.design, rec.speed_rpm, rate, st.rtol)
    n = min(a.size, rec.accel.size)
    return a[:n], n, status


def identify(ms: Measurements, st: Settings) -> Report:
    """Run steps 1-8 on the measurements (see module doc)."""
    measured, est = measure_parameters(ms)                        # steps 1-5
    computed, est2 = compute_non_measurable(ms, measured, st)      # steps 6-7
    est.update(est2)
    initial = {**measured, **computed}
    names = TUNABLE[: st.n_tuned]
    rec = ms.test
    # noise floor of the accelerometer from the base-circle dwell before the rise
    dwell = rec.accel[: rec.dwell_samples]
    noise_rms = float(np.std(dwell)) if dwell.size > 10 else 0.0
    eps = max(st.epsilon, st.noise_margin * noise_rms)
    a0, n0, _ = _simulate(initial, ms, rec, st)
    delta0 = dmp.calibration_error(rec.accel[:n0], a0)                       # eq. 11
    start = dict(initial)
    if "k_c" in names and math.sqrt(delta0) > eps:
        # the misfit is multimodal in k_c (ringing phase): start step 8 from the k_c
        # whose model record rings at the measured frequency
        start["k_c"], ratios = match_contact_frequency(ms, initial, st)
        est["k_c_frequency_match"] = start["k_c"]
        est["frequency_match_runs"] = float(len(ratios))
    misfit = _Misfit(ms, st, start, names)
    misfit.hist_d.append(math.sqrt(delta0))
    misfit.hist_p.append([initial[k] for k in names])
    rep = Report(measured=measured, estimates=est, initial=initial, final=dict(initial),
                 tuned_names=names, delta_initial=math.sqrt(delta0),
                 delta_final=math.sqrt(delta0), epsilon_eff=eps, noise_rms=noise_rms,
                 tuned=False, accepted=math.sqrt(delta0) <= eps, delta_validation=float("nan"),
                 t=rec.t[:n0], a_measured=rec.accel[:n0], a_initial=a0, a_final=a0)
    if not rep.accepted and names:
        _tune(rep, misfit, eps, n0)                                           # step 8
    rep.history_delta, rep.history_params = misfit.hist_d, misfit.hist_p
    av, nv, _ = _simulate(rep.final, ms, ms.validation, st)
    rep.delta_validation = math.sqrt(dmp.calibration_error(ms.validation.accel[:nv], av))
    return rep


class _Misfit:
    """Step 8's objective: the model record minus the measured one (eq. 11 as a residual
    vector), in log-parameters theta (p_k = p_k,start exp(theta_k)), with its Jacobian.

    Keeps the history of Delta and of the tuned parameters over every model run, and the
    last residual (least_squares asks for the Jacobian at the point it just evaluated).
    """

    def __init__(self, ms: Measurements, st: Settings, start: dict[str, float],
                 names: tuple[str, ...]) -> None:
        self.ms, self.st, self.start, self.names = ms, st, start, names
        self.rec = ms.test
        self.x0 = np.array([start[k] for k in names])
        self.hist_d: list[float] = []
        self.hist_p: list[list[float]] = []
        self.cache: dict[bytes, np.ndarray] = {}

    def values_of(self, theta: np.ndarray) -> dict[str, float]:
        """Model values at log-parameters theta."""
        v = dict(self.start)
        v.update({k: float(self.x0[i] * math.exp(theta[i])) for i, k in enumerate(self.names)})
        return v

    def residual(self, theta: np.ndarray) -> np.ndarray:
        """(a_model - a_measured) / sqrt(N) (m/s^2); a failed run is a large, finite misfit."""
        key = np.asarray(theta, float).tobytes()
        if key in self.cache:
            return self.cache[key]
        rec = self.rec
        a, n, status = _simulate(self.values_of(theta), self.ms, rec, self.st)
        r = np.full(rec.accel.size, 1e3)
        if status == "ok":
            r[:n] = a - rec.accel[:n]
        r /= math.sqrt(rec.accel.size)
        self.hist_d.append(float(math.sqrt(np.sum(r * r))))
        self.hist_p.append([float(v) for v in self.x0 * np.exp(theta)])
        self.cache.clear()
        self.cache[key] = r
        return r

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """Forward differences with a fixed step in log-parameters: scipy's relative step
        would collapse to sqrt(eps) at theta = 0, far below the integrator noise."""
        st = self.st
        r0 = self.residual(theta)
        J = np.empty((r0.size, theta.size))
        for j in range(theta.size):
            e = np.array(theta, float)
            e[j] += st.fd_step if e[j] + st.fd_step <= math.log(st.bound_factor) \
                else -st.fd_step
            J[:, j] = (self.residual(e) - r0) / (e[j] - theta[j])
        self.cache.clear()
        self.cache[np.asarray(theta, float).tobytes()] = r0
        return J

    def solve(self, theta0: np.ndarray, lb: np.ndarray):
        """least_squares from theta0 within [lb, -lb] (the bound factor, log-parameters)."""
        st = self.st
        return least_squares(self.residual, theta0, jac=self.jacobian, bounds=(lb, -lb),
                             x_scale=1.0, xtol=st.xtol, ftol=st.ftol, gtol=1e-10,
                             max_nfev=st.max_nfev)


def _tune(rep: Report, misfit: _Misfit, eps: float, n0: int) -> None:
    """Step 8: tune the names by least squares, restarting from the optimum while Delta
    stays above epsilon; the tuned values, Delta and identifiability go into ``rep``."""
    names, st, rec = misfit.names, misfit.st, misfit.rec
    lb = np.full(len(names), -math.log(st.bound_factor))
    sol = misfit.solve(np.zeros(len(names)), lb)
    # Delta still above epsilon: the fit may sit in a local minimum (the misfit of a
    # ringing signal is not convex); restart from the optimum with each parameter but
    # k_c moved by +-restart_step (k_c is pinned by the frequency match)
    starts = [(j, s) for j, k in enumerate(names) if k != "k_c"
              for s in (st.restart_step, -st.restart_step)][: st.restarts]
    for j, s in starts:
        if math.sqrt(2.0 * sol.cost) <= eps:
            break
        th = np.clip(sol.x + s * np.eye(len(names))[j], lb, -lb)
        alt = misfit.solve(th, lb)
        if alt.cost < sol.cost:
            sol = alt
    rep.tuned = True
    rep.final = misfit.values_of(sol.x)
    rep.delta_final = float(math.sqrt(2.0 * sol.cost))
    rep.accepted = rep.delta_final <= eps
    rep.nfev = len(misfit.hist_d) - 1          # model runs of step 8 (residuals + Jacobians)
    rep.optimizer_status, rep.optimizer_message = sol.status, sol.message
    _identifiability(rep, sol.jac, sol.fun, names, st)
    rep.a_final = (sol.fun * math.sqrt(rec.accel.size) + rec.accel)[:n0]  # no re-run


def local_identifiability(ms: Measurements, st: Settings, values: dict[str, float],
                          names: tuple[str, ...], h: float | None = None) -> Report:
    """Identifiability of ``names`` at ``values`` without tuning: forward-difference
    Jacobian of the residual in log-parameters (len(names) + 1 simulations)."""
    rec = ms.test
    n = rec.accel.size
    h = st.fd_step if h is None else h

    def res(v: dict[str, float]) -> np.ndarray:
        a, k, _ = _simulate(v, ms, rec, st)
        r = np.full(n, 1e3)
        r[:k] = a - rec.accel[:k]
        return r / math.sqrt(n)

    r0 = res(values)
    J = np.empty((n, len(names)))
    for j, k in enumerate(names):
        v = dict(values)
        v[k] = values[k] * math.exp(h)
        J[:, j] = (res(v) - r0) / h
    d = float(math.sqrt(np.sum(r0 * r0)))
    rep = Report(measured={}, estimates={}, initial=dict(values), final=dict(values),
                 tuned_names=tuple(names), delta_initial=d, delta_final=d,
                 epsilon_eff=float("nan"), noise_rms=float("nan"), tuned=False,
                 accepted=False, delta_validation=float("nan"))
    _identifiability(rep, J, r0, names, st)
    return rep


def _identifiability(rep: Report, jac: np.ndarray, fun: np.ndarray, names, st: Settings
                     ) -> None:
    """Condition number of the Jacobian (log-parameters), correlations and relative
    standard errors from the Gauss-Newton covariance sigma^2 (J^T J)^-1, and the
    practical-identifiability measure ``misfit_change``."""
    J = np.asarray(jac, float)
    sv = np.linalg.svd(J, compute_uv=False)
    rep.condition_number = float(sv[0] / sv[-1]) if sv[-1] > 0 else float("inf")
    n_data, n_par = J.shape
    sigma2 = float(np.sum(fun ** 2)) / max(n_data - n_par, 1)
    JtJ = J.T @ J
    cov = sigma2 * np.linalg.pinv(JtJ)
    std = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(std, std)
    rep.correlation = np.nan_to_num(corr)
    rep.rel_std = {k: float(s) for k, s in zip(names, std, strict=True)}  # log-space = rel.
    # practical identifiability (the paper's warning: different parameter sets give
    # similar Delta): the relative change of p_j that, with the other tuned parameters
    # re-fitted (linearised), raises the rms calibration error by 10 %:
    #   Delta^2 (1.1^2 - 1) = dtheta_j^2 / [(J^T J)^-1]_jj
    Cjj = np.clip(np.diag(np.linalg.pinv(JtJ)), 0.0, None)
    d_rms = math.sqrt(float(np.sum(fun ** 2)))
    rep.misfit_change = {k: float(d_rms * math.sqrt(c * (1.1 ** 2 - 1.0)))
                         for k, c in zip(names, Cjj, strict=True)}
    bad = [k for k, u in rep.misfit_change.items() if not u <= st.rel_change_max]
    if rep.condition_number > st.cond_max and not bad:
        bad = [names[int(np.argmax(std))]]
    rep.non_identifiable = tuple(bad)
    rep.identifiable = not bad and rep.condition_number <= st.cond_max
