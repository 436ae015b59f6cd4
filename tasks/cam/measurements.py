"""What the identification procedure is allowed to see: the readings of the virtual
instruments and the design data of the test-bed (cam drawing, test conditions). Nothing
here is a hidden parameter value; the procedure receives only a :class:`Measurements`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DesignData:
    """Known from drawings and data sheets (not identified). SI units."""

    base_radius: float
    lift: float
    nose_radius: float
    flank_radius: float
    roller_radius: float
    cam_width: float           # m, contact width b of eq. 2
    oil_density: float         # kg/m^3, lubricant data sheet
    gravity: float             # m/s^2


@dataclass(frozen=True)
class Record:
    """One accelerometer record on the test-bed: follower acceleration (S1) sampled from
    an encoder trigger at cam angle ``theta0``."""

    speed_rpm: float
    theta0: float              # rad, cam angle at the first sample
    t: np.ndarray              # s, from the trigger
    accel: np.ndarray          # m/s^2, measured (noisy)
    dwell_samples: int         # samples before the rise starts (base circle, a = 0 ideally)


@dataclass(frozen=True)
class Measurements:
    """Readings of every virtual experiment of steps 3 and 6 (SI units)."""

    design: DesignData
    m_f_reading: float                 # kg, scale
    m_r_reading: float
    m_s_reading: float
    spring_loads: np.ndarray           # N, static load steps on the return spring
    spring_deflections: np.ndarray     # m, measured
    preload_reading: float             # N, load cell with the spring at installed length
    shaft_torques: np.ndarray          # N m, static torques on the cam (motor end clamped)
    shaft_twists: np.ndarray           # rad, measured
    torsion_decay_t: np.ndarray        # s, free torsional decay of the cam on its shaft
    torsion_decay_x: np.ndarray        # rad, measured twist
    torsion_sweep_w: np.ndarray        # rad/s, harmonic torque excitation frequencies
    torsion_sweep_amp: np.ndarray      # rad/(N m), measured steady amplitude per unit torque
    spring_decay_t: np.ndarray         # s, free decay of the follower on its spring (no cam)
    spring_decay_x: np.ndarray         # m, measured displacement
    t_oil: float                       # s, Engler viscometer flow time of 200 cm^3 of oil
    t_water: float                     # s, same for water
    test: Record                       # identification record (step 6)
    validation: Record                 # second speed, for validation only
    holdout: Record | None = None      # third speed, never shown to the procedure's fit or
                                       # validation: scored by the task (prediction error)
