"""Parameters of the model-based experts: every gain, weight and threshold, documented where set."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["PD", "WbcWeights", "WbcParams", "GaitParams", "LoadParams", "ExpertParams"]


@dataclass(frozen=True)
class PD:
    """Task-space PD: a_des = a_ref + kp (x_ref - x) + kd (v_ref - v)."""

    kp: float
    kd: float


@dataclass(frozen=True)
class WbcWeights:
    """Weights of the QP's least-squares tasks (rows are in m/s^2 or rad/s^2 units)."""

    com_xy: float = 30.0  #: horizontal CoM acceleration (through the contact forces)
    com_xy_step_down: float = 60.0  #: the same while a discrete step goes down by GaitParams.step_down_drop or more (current or next swing): at 30 the CoM lags behind the stance heel on a 0.12 m step down; on stepping stones (drops ≤ 0.07 m) 60 falls
    pelvis_z: float = 10.0  #: pelvis height
    pelvis_rot: float = 5.0  #: pelvis orientation (level, heading)
    torso_rot: float = 5.0  #: torso orientation (roll, pitch, yaw commands)
    swing: float = 50.0  #: swing foot 6-D pose
    hand: float = 3.0  #: hand 6-D pose (upper expert)
    posture_legs: float = 0.05  #: legs toward the nominal posture
    posture_waist: float = 0.2  #: waist toward the nominal posture
    posture_arms: float = 0.5  #: arms toward their (IK or nominal) posture
    ang_momentum: float = 0.0  #: centroidal moment of the contact forces toward zero
    reg_qdd: float = 1e-5  #: q̈ regulariser
    reg_force: float = 1e-7  #: contact-force regulariser (N^-2)
    reg_tau: float = 1e-6  #: torque regulariser (Nm^-2)


@dataclass(frozen=True)
class WbcParams:
    """Inverse-dynamics QP: contact model, task gains and weights."""

    mu: float = 0.7  #: friction coefficient of the 4-sided pyramids (below the sim's 1.0)
    fz_min: float = 2.0  #: minimum normal force per contact point in contact (N)
    pelvis_z_acc: tuple[float, float] = (
        -4.0,
        4.0,
    )  #: bounds of the pelvis-height task acceleration (m/s²): a fast-falling reference (reach cap at 1 m/s, kd 25) asked for 60–280 N of 343 N of total normal force during long step-down swings; the lateral CoM acceleration (∝ f_z) collapsed with it and the DCM ran off (stepping_stones, noisy seed 5)
    com_z_acc_max_swing: float | None = (
        None  #: while a foot swings, the stance contact forces may accelerate the CoM upward by at most this (m/s²; a hard bound on Σ f_z; None: free). Free, the QP lifts the whole body to raise a swing foot off a stretched rear leg (bullet_dodge, lift-off onto a 0.10–0.12 m stone: Σ f_z 770–900 N = 2.3–2.6 mg, the stance foot unloaded for 60 ms and slid 2–8 cm). Off: at 3.0, noisy seeds (20, reset noise ×1) bullet_dodge falls 20/20 → 15/20 but stepping_stones 9/20 → 14/20 (far bank 5 cm nearer in both); at 5.0 both worse
    )
    pelvis_z_acc_swing_only: bool = True  #: bound it only while a foot swings (double support may crouch fast for a long next step)
    contact_kd: float = 20.0  #: contact constraint J q̈ + J̇ q̇ = -contact_kd J q̇ (1/s), removes drift
    torque_margin: float = 0.95  #: fraction of the URDF effort the QP may use
    limit_margin: float = 0.05  #: joint-range margin (rad) kept by the q̈ bounds of unconstrained joints
    limit_margin_frac: float = 0.05  #: ... at most this fraction of the joint's range
    limit_horizon: float = 0.08  #: look-ahead (s) of those bounds: q + q̇T + q̈T²/2 inside the range
    com: PD = PD(0.0, 0.0)  #: unused: horizontal CoM follows the DCM law a = ω²(c − p_cmd)
    pelvis_z: PD = PD(150.0, 25.0)
    pelvis_rot: PD = PD(150.0, 25.0)
    torso_rot: PD = PD(150.0, 25.0)
    swing: PD = PD(600.0, 50.0)
    hand: PD = PD(200.0, 28.0)
    posture: PD = PD(40.0, 12.0)
    leg_posture_kp_scale: float = 1.0  #: stand/walk: leg posture stiffness = this × posture.kp (damping unchanged)
    leg_posture_kp_scale_step: float = 0.25  #: the same when stepping (wide, uneven stances are far from q0)
    leg_posture_blend_time: float = 0.5  #: time constant (s) of the scale's return to the stand/walk value
    leg_posture_kd_step: float = 35.0  #: damping (1/s) of the legs' posture task when stepping, q̈_ref = scale·kp (q0 − q) − kd q̇ (stand/walk, waist and arms: posture.kd; blended with the stiffness scale). Noisy seeds (20, reset noise ×1) fall, bullet_dodge / stepping_stones / stairs_box: kd 12 10/10, 6/10, 10/10 (10 seeds); 20: 3/10, 3/10; 30: 6/20, 1/20, 1/20; 35: 2/20, 2/20, 1/20; 40: 6/20, 3/20; 45: 6/10, 5/10; 0 and 3: 10/10 both. In walking 35 made the bench's walk_0.4 and a 60 N push from behind fall
    weights: WbcWeights = field(default_factory=WbcWeights)


@dataclass(frozen=True)
class GaitParams:
    """Timing and geometry of stepping and walking (times in s, lengths in m)."""

    step_duration: float = 1.0  #: discrete step duration when the phase rate is unknown
    gait_period: float = 0.8  #: walking period (a left and a right swing) when unknown
    stance_width: float = 0.20  #: nominal lateral distance between the foot frames while walking
    dcm_gain: float = 3.0  #: k of p_cmd = p_ref + (1 + k/ω)(ξ − ξ_ref)
    zmp_forward: float = 0.035  #: ZMP reference ahead of the foot frame (sole centre: (l_f − l_r)/2)
    lookahead_steps: int = 4  #: walking footsteps planned ahead for the DCM reference
    touchdown_force: float = 40.0  #: vertical sole force (N) that counts as contact
    horizontal_end: float = 0.9  #: swing progress at which the foot is over its target (then descends)
    level_tolerance: float = 0.02  #: |Δz| below this is a level step (m)
    up_horizontal_start: float = 0.0  #: step up: the foot lifts alone until this progress (clears the riser)
    riser_rise: float = 0.10  #: a step up by this much or more (a stair riser) holds its forward move back until the sole clears the riser (no terrain map: the riser may stand right ahead of the toe); stepping stones (rises ≤ 0.08 m) keep the plain window (a lift-first window broke their long swings). Toe on the nosing without it: 0.12 m stairs fell at the 4th step (T 1.0 s) or the 2nd (T 1.4 s)
    riser_min_swing: float = 0.45  #: ... only for swings this long or longer (s): with 0.4 s swings (1.0 s steps) the held-back trailing swing of the bench's 0.12 m step up fell (it passes with the plain window) and the stairs still fell at the 5th step; with it the 0.12 m stairs climb at 1.2–1.6 s per step (swings 0.48–0.64 s), without it they fall at 1.2 and 1.4 s
    riser_leading: bool = False  #: ... the leading swing (onto a tread above the stance sole) gets it too (at riser_min_swing or longer) instead of the lift-first window; off: stairs_box at 1.6 s per high step fell in the leading swing onto tread 1 with it (the stance foot unloaded as the pelvis rose 0.1 m in 0.18 s, 21.4 s) and climbed all 3 treads onto the landing without it (29.7 s); the bench stairs pass either way (1.4 / 1.6 s: max tread error 5.7 / 7.4 mm without, 7.9 / 7.4 with)
    riser_trailing: bool = False  #: ... a trailing step-to swing (up by riser_rise or more onto the stance foot's level) gets the riser window at any swing time, not only from riser_min_swing. Off: on, stairs_box at 1.0 s per step no longer hit the first riser with the trailing toe but fell 0.2 s later (22.06 s vs 21.88 s: the held-back 0.35 m forward move at ~3 m/s kicked the stance foot off tread 1) and the bench's 1.0 s step_up_0.12 fell
    riser_gap: float = 0.04  #: ... assumed free distance ahead of the start toe (m): a tread-centred G1 sole (0.18 m) on a 0.30 m tread leaves 0.06 m
    riser_margin: float = 0.03  #: ... the sole is this far above the target height before the foot moves more than riser_gap forward (m)
    riser_horizontal_max: float = 0.5  #: ... latest swing progress at which the forward move starts (the window then ends at horizontal_end)
    step_down_drop: float = 0.10  #: a swing ending this much lower than it starts (m) uses WbcWeights.com_xy_step_down
    down_horizontal_end: float = 0.8  #: step down: the foot is over its target by this progress (clears the edge)
    rise_clearance_gain: float = 0.5  #: eq. 11 apex h = swing_clearance + gain · (target height above the stance sole)⁺
    velocity_gain: float = 1.0  #: walking step length uses v + k (v − v̄) (v̄: measured, low-passed)
    velocity_filter_tau: float = 0.8  #: time constant of v̄ (s)
    adapt_until: float = 0.7  #: walking footholds follow the DCM error until this swing progress
    walk_ds_recursion: bool = False  #: walking double support: exact recursion (else the anchored Hermite)
    adapt_gain: float = 1.0  #: weight of the projected DCM error (only with adapt_predict_steps = 0)
    adapt_predict_steps: int = (
        8  #: sub-steps of the LIPM prediction of the touch-down DCM error under the clipped ankle law (0: the plain projection (ξ − ξ_ref) e^{ω t_rem}, which double-counts what the ankle removes)
    )
    cop_margin: float = 0.015  #: ZMP beyond the sole less this margin (m) triggers step adaptation
    adapt_timing: bool = False  #: walking: also adapt the touch-down time when the step limits cut the foothold move
    adapt_timing_tol: float = 0.1  #: ... when less than (1 − this) of the wanted move gets through
    adapt_timing_min_error: float = 0.03  #: ... and the wanted move is at least this (m)
    min_swing_remaining: float = 0.1  #: timing adaptation keeps at least this much of a swing (s)
    max_adapt: float = 0.15  #: largest DCM step adaptation (m)
    touchdown_depth: float = 0.003  #: the swing reference ends this far below the target (m)
    light_contact_force: float = 5.0  #: sole force (N) that ends a swing once its planned time is over
    min_swing_time: float = 0.12  #: a lift-off delayed past this remaining swing time is skipped (s)
    early_contact_s: float = 0.8  #: swing progress after which a detected contact ends the swing
    descend_speed: float = 0.3  #: m/s the swing target keeps descending when no contact at φ = 0.7
    reach_ratio: float = 0.975  #: stance hip-ankle distance ≤ this × straight-leg length (knee stays bent)
    min_height: float = 0.45  #: commanded pelvis heights below this are clamped (deepest squat kept balanced; the sim's fall line is 0.35)
    max_crouch: float = 0.10  #: the reach cap lowers the pelvis below the command by at most this (m)
    pelvis_z_rate: float = 0.25  #: max rising rate of the pelvis height reference (m/s)
    pelvis_z_rate_down: float = 1.0  #: max lowering rate (fast: a falling reach cap must be met)
    unload_time: float = 0.08  #: the foot about to lift is unloaded over this time (s)
    load_time: float = 0.04  #: a landed foot takes up load over this time (s)
    start_shift_time: float = 0.3  #: a walk's first swing needs this much double support after the walk command (s): the generator starts walking 0.04 s before the right lift-off (DCM still between the feet, 0.12 m off the stance sole); an earlier lift-off is skipped and the left leads 0.42 s later
    max_lift_delay: float = 0.3  #: step mode: the longest the lift-off gate holds a swing past its phase (s); 0 = gate off. On (with lift_gate_max_stride): stairs_box no longer falls after the reach-stance steps (8.48 s -> 21.9 s; the DCM lagged 8 cm behind a 0.33 m wide stance transfer and ended behind the heels); applied to every stride it made the deterministic bullet_dodge fall (11.5 s) and the bench 0.12 m step down; noisy stones / bullet_dodge 4 seeds: same falls with and without (3/4, 4/4 at planner 42bd593)
    lift_gate_max_stride: float = 0.35  #: step mode: only swings moving the foot at most this far (m) wait at the gate
    lift_stance_load: float = 0.6  #: step mode: the stance sole must carry this fraction of the weight to lift
    lift_dcm_tol: tuple[float, float] = (
        0.04,
        0.015,
    )  #: step mode: |ξ − ξ_ref| (forward, lateral in the stance-foot frame, m) allowed at lift-off: the lateral ankle authority is ±2 cm, so a lateral error e at lift-off lands as ~e·e^{ωT} ≈ 5e
    latest_touchdown: float = 1.0  #: step mode: a swing delayed by the gate ends by this phase (1.0: it keeps its full duration unless lifted after φ = 0.6, and lands by the next step's start). At 0.85 a swing held the full max_lift_delay in a 1.0 s step had 0.1 s left to the nominal touch-down, under min_swing_time: the step was skipped (stepping_stones, deterministic, the last shuffle; planning it at 0.25 s made that run fall). Noisy seeds (20, ×1; leg_posture_kd_step 35) fall, bullet_dodge / stepping_stones / stairs_box: 2, 2, 1 with 1.0 and 2, 2, 1 with 0.85, with every commanded step touched at 1.0
    ds_time_factor: float | None = (
        1.3  #: step mode: the Hermite double support lasts at least this × the shortest time the soles' CoP range allows (per axis of the next stance foot's frame, the LIPM with the CoP held at the far edge of both soles), and the lift-off gate holds the swing until it ends (within max_lift_delay, strides of any length); None: it ends at the nominal lift-off. The closing step on the far bank (rear foot beside the front one from a 0.3 m stagger) asked ξ to cross 0.14 m sideways in 0.3 s with the CoP range 3.5 cm beyond it: it stalled, the gate lifted with a 0.1 m error and the robot fell. Falls in 80 noisy seeds (×1.0, 0–79), bullet_dodge / stepping_stones: None 11 / 3, 1.3: 7 / 3 (no seed that passed fell; stairs_box 0/40 both); 1.6 kept the deterministic runs, 2.0 made them fall
    )
    ds_cop_margin: float = 0.01  #: ... the soles' CoP extent is taken this far inside their edges (m)
    settle_time: float = 0.4  #: double support to the feet's middle when no step follows (s)
    apex_min: float = 0.05  #: swing apex above the higher of start/target (walking) (m)


@dataclass(frozen=True)
class LoadParams:
    """External-load estimate (a disturbance observer on the robot's linear momentum):
    F = m a_CoM − Σ f_feet − m g from the measured CoM acceleration and foot contact forces,
    low-passed. Its vertical part is a carried object's weight (applied at the holding hands while
    the command says an object is attached); its horizontal part is a steady push (a knee against a
    table: applied at the CoM while standing, the DCM reference shifted so the CoP stays centred)."""

    enabled: bool = True  #: estimate and compensate (needs the 3-D foot forces)
    filter_tau: float = 0.15  #: low-pass time constant of the estimate (s)
    max_vertical: float = 60.0  #: largest carried weight compensated (N)
    max_horizontal: float = 80.0  #: largest horizontal force compensated (N)
    horizontal_deadband: float = 5.0  #: horizontal estimates below this (N) are ignored (noise)
    max_shift: float = 0.07  #: largest DCM-reference shift from the horizontal force (m)
    use_known_mass: bool = False  #: runner: model the held object's mass from the command (``CommandFrame.attach_mass``, privileged) as a point mass at the hands instead of the estimate. Off: stairs_box with it fell at 20.00 s (flat step 6, a 0.24 m lateral stance change: ξ ran 0.15 m off sideways by lift-off, ZMP command saturated beyond the swing foot) vs 22.06 s with the estimate


@dataclass(frozen=True)
class ExpertParams:
    wbc: WbcParams = field(default_factory=WbcParams)
    gait: GaitParams = field(default_factory=GaitParams)
    load: LoadParams = field(default_factory=LoadParams)
    policy_dt: float = 0.02  #: 50 Hz action period Δ of the predictive PD target
