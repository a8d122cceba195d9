"""Typed configuration of the MuJoCo execution layer (every threshold documented where it is set)."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["FallConfig", "ResetNoise", "DomainRandomization", "ContactConfig", "SimConfig"]


@dataclass(frozen=True)
class FallConfig:
    """A fall: the pelvis too low above the terrain under it, or the torso tilted too far.

    ``min_pelvis_height``: 0.35 m above the terrain below the pelvis. G1 stands at 0.76 m and the
    lowest posture command the scenarios use is 0.55 m, so 0.35 m is only reached by a collapse.
    ``max_torso_tilt``: 1.0 rad (57°) between the torso z axis and world z. Reaching postures
    pitch the torso by up to ~0.5 rad; beyond 1 rad G1 cannot recover.
    """

    min_pelvis_height: float = 0.35
    max_torso_tilt: float = 1.0


@dataclass(frozen=True)
class ResetNoise:
    """Uniform reset noise, each component drawn in [-x, x] (0 = deterministic reset)."""

    joint_pos: float = 0.0  # rad, added to every joint of the nominal posture
    joint_vel: float = 0.0  # rad/s
    base_xy: float = 0.0  # m
    base_yaw: float = 0.0  # rad
    base_lin_vel: float = 0.0  # m/s


@dataclass(frozen=True)
class DomainRandomization:
    """Ranges of the randomisation hooks :meth:`MujocoEnv.randomize` draws from (uniform).

    Scales are multiplicative ranges ``(lo, hi)``; ``(1, 1)`` disables a hook. ``latency_steps``
    is a range of whole simulator steps by which each new PD target is delayed.
    """

    friction: tuple[float, float] = (1.0, 1.0)  # scale of every geom's sliding friction
    link_mass: tuple[float, float] = (1.0, 1.0)  # scale of each robot body's mass (and inertia)
    kp: tuple[float, float] = (1.0, 1.0)  # scale of each actuator's kp
    kd: tuple[float, float] = (1.0, 1.0)  # scale of each actuator's kd
    latency_steps: tuple[int, int] = (0, 0)  # inclusive range of simulator steps of action delay


@dataclass(frozen=True)
class ContactConfig:
    """Foot contact sensing.

    ``touch_force``: a foot is in contact when the vertical contact force on it exceeds 20 N
    (~6 % of G1's 35 kg weight): above sensor-noise-free MuJoCo contact chatter at touch-down,
    far below a loaded foot.
    """

    touch_force: float = 20.0


@dataclass(frozen=True)
class SimConfig:
    """Simulator and control rates.

    ``timestep`` 0.005 s with ``decimation`` 4 gives the 50 Hz policy rate. Why 5 ms: the stiffest
    PD loop (ankle kp 150 on ~0.01 kg m² reflected inertia, ω ≈ 120 rad/s) has ω·dt ≈ 0.6, well
    inside the semi-implicit integrator's stability bound (2) with the damping handled implicitly
    (``implicitfast``), contacts use MuJoCo's default 20 ms time constant (needs dt ≤ 10 ms), and it
    costs 2.5x fewer steps than 2 ms for training. ``None`` keeps the robot config's timestep.
    """

    timestep: float | None = 0.005
    decimation: int = 4
    fall: FallConfig = field(default_factory=FallConfig)
    reset_noise: ResetNoise = field(default_factory=ResetNoise)
    contact: ContactConfig = field(default_factory=ContactConfig)
    #: MuJoCo solref (time constant s, damping ratio) of the carry welds that hold an object in a
    #: hand: a compliant grasp (3.1 mm of sag under a 2 kg box; MuJoCo's default 0.02 s: 0.4 mm),
    #: so two hands moving relative to each other do not squeeze the object like a rigid chain.
    grasp_solref: tuple[float, float] = (0.08, 1.0)
    #: Height-map patch of the privileged observation: n x n samples, spacing (m).
    height_scan_n: int = 11
    height_scan_spacing: float = 0.1
    #: Kinematic mode (``MujocoEnv.step_kinematic``): the written posture is sunk by this much (m)
    #: so resting soles penetrate the ground and their contact force is measured.
    kinematic_sink: float = 0.002
    #: Offscreen render size (video).
    render_width: int = 640
    render_height: int = 480

    @property
    def policy_dt(self) -> float:
        assert self.timestep is not None
        return self.timestep * self.decimation
