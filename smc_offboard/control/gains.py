"""Gains and limits of the cascade (SPEC §5, paper Table II): frozen, documented, YAML-loaded."""

from __future__ import annotations

import math
from dataclasses import dataclass

from smc_offboard.params import param

LEAK = "leak"
MORENO_OSORIO = "moreno_osorio"


@dataclass(frozen=True)
class ErlGains:
    """One outer channel (X or Y): surface slope Kp and the exponential reaching law (eq. 14)."""

    kp: float = param(1.0, "1/s", "surface slope Kp in S = ė + Kp e (eq. 12)", lo=0.0)
    k1: float = param(0.1, "m/s^2", "switching gain K_i1", lo=0.0)
    k2: float = param(0.5, "1/s", "linear gain K_i2", lo=0.0)
    delta0: float = param(0.1, "1", "N(S) floor δ0, 0 < δ0 ≤ 1", lo=1e-6, hi=1.0)
    a: float = param(2.0, "1", "N(S) rate a > 0", lo=1e-9)
    p: float = param(3.0, "1", "N(S) exponent p > 0", lo=1e-9)
    ki: float = param(
        0.0, "1/s^2", "Ki of the integral surface S = ė + Kp e + Ki ∫e; 0: eq. 12", lo=0.0
    )
    surface_integral_limit: float = param(3.0, "m/s", "anti-windup: |Ki ∫e| ≤ limit", lo=0.0)
    boundary_layer: float = param(
        0.0, "m/s", "width of sign(S) → clip(S / width, −1, 1); 0 keeps eq. 16's sign", lo=0.0
    )


@dataclass(frozen=True)
class StaGains:
    """One inner channel (Z, φ, θ or ψ): Kp and the modified super-twisting law (eq. 14–15)."""

    kp: float = param(1.0, "1/s", "surface slope Kp in S = ė + Kp e (eq. 12)", lo=0.0)
    k1: float = param(1.0, "unit/s^2 per sqrt(S)", "K_j1 on |S|^½ sign(S)", lo=0.0)
    k2: float = param(1.0, "1/s", "linear gain K_j2 on S", lo=0.0)
    k3: float = param(1.0, "unit/s^3", "switching gain K_j3 of the integral ϖ", lo=0.0)
    k4: float = param(1.0, "1/s", "integral leak K_j4 (or its S gain)", lo=0.0)
    integral_form: str = param(
        LEAK,
        "",
        "ϖ̇ = −K3 sign(S) − K4 ϖ (leak, the paper's and the default; Table II's gains need it) "
        "or − K4 S (moreno_osorio, holds a constant disturbance), SPEC §5",
        choices=(LEAK, MORENO_OSORIO),
    )
    integral_limit: float = param(50.0, "unit/s^2", "saturation |ϖ| ≤ limit (anti-windup)", lo=0.0)
    ki: float = param(
        0.0, "1/s^2", "Ki of the integral surface S = ė + Kp e + Ki ∫e; 0: eq. 12", lo=0.0
    )
    surface_integral_limit: float = param(3.0, "unit/s", "anti-windup: |Ki ∫e| ≤ limit", lo=0.0)


@dataclass(frozen=True)
class CascadeGains:
    """The six channels, paper Table II and Kp = diag(1, 1, 1, 5, 5, 5), with the paper's leak:
    with these gains the Moreno–Osorio integral loses (docs/results/tuning.md, *Making the
    sliding mode win*)."""

    x: ErlGains = param(ErlGains(), "", "X channel, ERL")
    y: ErlGains = param(ErlGains(), "", "Y channel, ERL")
    z: StaGains = param(StaGains(1.0, 2.0, 2.0, 2.0, 2.0, LEAK), "", "Z channel, STA")
    roll: StaGains = param(StaGains(5.0, 1.5, 7.5, 7.5, 7.5, LEAK), "", "φ channel, STA")
    pitch: StaGains = param(StaGains(5.0, 0.1, 1.0, 1.0, 1.0, LEAK), "", "θ channel, STA")
    yaw: StaGains = param(StaGains(5.0, 1.0, 5.0, 5.0, 5.0, LEAK), "", "ψ channel, STA")


@dataclass(frozen=True)
class Limits:
    """Every saturation of the cascade, named (SPEC §5)."""

    tilt_max_rad: float = param(
        math.radians(35.0), "rad", "clip of φ* and θ* (asin arguments)", lo=0.0, hi=1.5
    )
    thrust_min_n: float = param(2.0, "N", "τ1 is clipped to [−4 f_max, −thrust_min_n]", lo=0.0)
    thrust_hat_floor_n: float = param(
        1.0, "N", "|τ̂1| below this uses −m g in the position law", lo=1e-6
    )
    envelope_tilt_rad: float = param(
        math.radians(75.0),
        "rad",
        "tilt acos(cφ cθ) beyond this is out of envelope: the laws refuse",
        lo=0.1,
        hi=1.55,
    )


@dataclass(frozen=True)
class ControllerParams:
    """Everything the cascade needs besides the vehicle model."""

    gains: CascadeGains = param(CascadeGains(), "", "channel gains (Table II)")
    limits: Limits = param(Limits(), "", "saturations and envelope")
    thrust_delay_s: float = param(0.006, "s", "L of τ̂1(t) = τ1(t − L), SPEC §4", lo=0.0, hi=1.0)
