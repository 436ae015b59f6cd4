"""Damping and calibration formulas of section 4-5 (eq. 2-7, 9-11), plus the signal
processing that turns a free decay or a frequency sweep into their inputs. SI units."""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import find_peaks, savgol_filter


def squeeze_film_damping(eta: float, b: float, R1: float, R2: float, t_f: float) -> float:
    """Eq. 2: viscous damping of the lubricant film between roller (R1) and cam (R2) of
    width b, film thickness t_f, viscosity eta: 12 pi eta b [R1 R2/(R1+R2)/(2 t_f)]^1.5
    (N s/m)."""
    return 12.0 * math.pi * eta * b * (R1 * R2 / (R1 + R2) / (2.0 * t_f)) ** 1.5


def empirical_joint_damping(p_mean_MPa: float, m: float, k: float) -> float:
    """Eq. 3: c = 0.31 / P_m^(1/3) * m omega_n / pi for a narrow lubricated joint, mean oil
    pressure P_m in MPa, omega_n = sqrt(k/m) (N s/m)."""
    return 0.31 / p_mean_MPa ** (1.0 / 3.0) * m * math.sqrt(k / m) / math.pi


def engler_degree(t_fluid: float, t_water: float) -> float:
    """Eq. 10: Engler degree E = t_f / t_w (flow times of 200 cm^3 at 20 C) (1)."""
    return t_fluid / t_water


def ubbelohde_viscosity(rho: float, E: float) -> float:
    """Eq. 9: c_L = rho (7.3 E - 6.3/E) 1e-6 (Pa s; the bracket is the kinematic viscosity
    in mm^2/s)."""
    return rho * (7.3 * E - 6.3 / E) * 1e-6


def log_decrement_c(lam: float, m: float, omega_n: float) -> float:
    """Eq. 5 (small damping): c = lambda m omega_n / pi (N s/m or N m s/rad)."""
    return lam * m * omega_n / math.pi


def log_decrement_exact(lam: float, m: float, omega_d: float) -> tuple[float, float, float]:
    """Exact viscous relations behind eq. 4: zeta = lambda/sqrt(4 pi^2 + lambda^2),
    omega_n = omega_d/sqrt(1-zeta^2), c = 2 zeta m omega_n. Returns (c, zeta, omega_n)."""
    zeta = lam / math.sqrt(4.0 * math.pi ** 2 + lam * lam)
    omega_n = omega_d / math.sqrt(1.0 - zeta * zeta)
    return 2.0 * zeta * m * omega_n, zeta, omega_n


def half_power_hysteretic(w1: float, w2: float, wn: float) -> float:
    """Eq. 6: hysteretic damping (loss factor) c_h = (omega_2 - omega_1)/omega_n (1)."""
    return (w2 - w1) / wn


def half_power_viscous(w1: float, w2: float, wn: float, k: float, m: float) -> float:
    """Eq. 7: viscous damping c_v = sqrt(k m) (omega_2 - omega_1)/omega_n."""
    return math.sqrt(k * m) * (w2 - w1) / wn


def calibration_error(r_d: np.ndarray, r_s: np.ndarray, w: np.ndarray | float | None = None
                      ) -> float:
    """Eq. 11: Delta = sum_i (r_d,i - r_s,i)^2 w_i; default w_i = 1/N (mean square)."""
    r_d, r_s = np.asarray(r_d, float), np.asarray(r_s, float)
    if w is None:
        w = 1.0 / r_d.size
    return float(np.sum((r_d - r_s) ** 2 * w))


def decay_peaks(t: np.ndarray, x: np.ndarray, noise_floor: float, min_snr: float = 10.0
                ) -> tuple[np.ndarray, ...]:
    """Successive extremes (both signs) of a free decay about its final value, kept while
    above ``min_snr`` x the noise floor; a release from rest at t[0] counts as the first
    extreme.
    Returns times, absolute amplitudes, signs."""
    raw = np.asarray(x, float) - np.median(x[-max(len(x) // 10, 1):])
    x, half = _smooth(raw, noise_floor)
    w2 = max(2, int(half / 4))
    out_t, out_a, out_s = [], [], []
    for sgn in (1.0, -1.0):
        idx, _ = find_peaks(sgn * x, prominence=3.0 * noise_floor)
        tp, ap = [], []
        for i in idx:
            # parabola through the raw samples around the extreme: its vertex is the
            # amplitude (no max-of-noisy-samples bias)
            lo, hi = max(i - w2, 0), min(i + w2 + 1, raw.size)
            if hi - lo < 3:
                tp.append(t[i])
                ap.append(sgn * raw[i])
                continue
            tc = t[lo:hi] - t[i]
            c2, c1, c0 = np.polyfit(tc, sgn * raw[lo:hi], 2)
            tv = -c1 / (2 * c2) if c2 < 0 and abs(c1 / (2 * c2)) <= abs(tc).max() else 0.0
            tp.append(t[i] + tv)
            ap.append(c0 + c1 * tv + c2 * tv * tv)
        out_t.append(np.array(tp))
        out_a.append(np.array(ap))
        out_s.append(np.full(idx.size, sgn))
    tt, aa, ss = (np.concatenate(v) for v in (out_t, out_a, out_s))
    order = np.argsort(tt)
    tt, aa, ss = tt[order], aa[order], ss[order]
    if abs(x[0]) > (aa[0] if aa.size else 0.0):   # released from rest: t[0] is a peak
        tt, aa, ss = np.r_[t[0], tt], np.r_[abs(x[0]), aa], np.r_[np.sign(x[0]), ss]
    keep = aa > min_snr * noise_floor    # near the floor noise biases |A| upwards
    # stop at the first peak below the floor: later ones are noise
    if not keep.all():
        n = int(np.argmin(keep))
        tt, aa, ss = tt[:n], aa[:n], ss[:n]
    return tt, aa, ss


def _smooth(x: np.ndarray, noise_floor: float) -> tuple[np.ndarray, float]:
    """Savitzky-Golay software filter (cubic, ~1/6 of a half period wide) so that noise
    does not create false extremes; the half period (samples, also returned) comes from a
    first, light pass."""
    x0 = savgol_filter(x, 11, 3) if x.size > 11 else x
    idx = np.sort(np.concatenate([find_peaks(s * x0, prominence=3.0 * noise_floor)[0]
                                  for s in (1.0, -1.0)]))
    if idx.size < 1:
        return x0, 8.0
    half = float(np.median(np.diff(np.r_[0, idx]))) if idx.size > 1 else float(idx[0])
    w = max(5, int(half / 6.0) | 1)
    return (savgol_filter(x, w, 3) if x.size > w else x0), half


def log_decrement_fit(t: np.ndarray, x: np.ndarray, noise_floor: float,
                      min_snr: float = 10.0) -> tuple[float, float, int]:
    """Logarithmic decrement (per full period) and damped angular frequency from a free
    decay: least-squares line through ln|A_k| against half-period index k (eq. 4 applied to
    all successive extremes). Returns (lambda, omega_d, number of extremes used)."""
    tt, aa, _ = decay_peaks(t, x, noise_floor, min_snr)
    if tt.size < 2:
        raise ValueError("free decay: fewer than two extremes above the noise floor")
    k = np.arange(tt.size)
    slope = np.polyfit(k, np.log(aa), 1)[0]            # ln-amplitude drop per half period
    half_period = np.polyfit(k, tt, 1)[0]
    return -2.0 * slope, math.pi / half_period, int(tt.size)


def half_power_points(w: np.ndarray, amp: np.ndarray) -> tuple[float, float, float]:
    """Peak frequency and the two half-power frequencies (amplitude = peak/sqrt 2) of a
    sampled frequency response, by parabolic peak refinement and linear interpolation.
    Returns (omega_1, omega_peak, omega_2)."""
    w, amp = np.asarray(w, float), np.asarray(amp, float)
    i = int(np.argmax(amp))
    if i == 0 or i == w.size - 1:
        raise ValueError("half-power: the peak lies at the edge of the sweep")
    # parabola through the three highest points (in w, amp)
    cf = np.polyfit(w[i - 1:i + 2], amp[i - 1:i + 2], 2)
    w_pk = -cf[1] / (2.0 * cf[0])
    a_pk = float(np.polyval(cf, w_pk))
    level = a_pk / math.sqrt(2.0)
    lo = np.flatnonzero(amp[:i] < level)
    hi = np.flatnonzero(amp[i:] < level)
    if lo.size == 0 or hi.size == 0:
        raise ValueError("half-power: the response does not fall to peak/sqrt(2) inside "
                         "the sweep (damping too high or sweep too narrow)")
    j = lo[-1]
    w1 = float(np.interp(level, [amp[j], amp[j + 1]], [w[j], w[j + 1]]))
    k = i + hi[0]
    w2 = float(np.interp(level, [amp[k], amp[k - 1]], [w[k], w[k - 1]]))
    return w1, float(w_pk), w2
