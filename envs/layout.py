"""The simulator's clock and the layout of the arrays its compiled code shares.

The physics step (:func:`envs.interface.advance_period`) is compiled with numba, which
takes flat numeric arrays, not objects; this module names every slot of those arrays, so
that every module reads them by name and none by position.  It imports nothing but the
standard library, so any module may import it.

A stride of ``range`` assigns each block; ``N_*`` is each block's length.
"""

from __future__ import annotations

# -- clock ------------------------------------------------------------------------------
SAMPLE_PERIOD_S = 1e-3  # FSR sampling period of both rigs (NI PXIe-6363 at 1 kHz)
PHYSICS_TIMESTEP_S = 2e-4  # MuJoCo timestep
FRAME_SKIP = int(round(SAMPLE_PERIOD_S / PHYSICS_TIMESTEP_S))  # physics steps per sample (5)

# -- pads: parameters, one row per pad (thumb first) --------------------------------------
PAD_ANCHOR_X, PAD_ANCHOR_Y, PAD_ANCHOR_Z = 0, 1, 2  # pad point, world frame, thumb at q=0 (m)
PAD_ON_THUMB = 3  # 1.0 if the pad moves with the thumb slide, else 0.0
PAD_K_NORMAL = 4  # silicone normal stiffness (N/m)
PAD_K_TANGENT = 5  # silicone shear (bristle) stiffness (N/m)
PAD_C_NORMAL = 6  # normal damping (N*s/m)
PAD_C_TANGENT = 7  # shear damping (N*s/m)
PAD_MU0 = 8  # rate-and-state friction: the coefficient at v = 0 on a fresh contact (theta = 0)
PAD_RS_A = 9  # direct-effect coefficient a: mu rises by a*ln(1 + v/v0)
PAD_RS_B = 10  # state (aging) coefficient b: mu rises by b*ln(1 + theta*v0/D_c)
# The sensor's axis is tilted up from the horizontal grasp axis by beta; the kernel takes
# cos(beta) and sin(beta), not beta, because it runs 5000 times a second (a sixth of its
# time went on computing them).
PAD_SENSOR_COS = 11  # cos(beta)
PAD_SENSOR_SIN = 12  # sin(beta)
PAD_RS_DC_M = 13  # characteristic slip distance D_c over which the contact renews itself (m)
PAD_RS_V0_M_S = 14  # reference velocity v0 of the rate-and-state law (m/s)
N_PAD_PARAMS = 15

# -- pads: state carried between physics steps ------------------------------------------
STATE_BRISTLE_X, STATE_BRISTLE_Y, STATE_BRISTLE_Z = 0, 1, 2  # bristle stretch, world (m)
STATE_SLIDE_SPEED = 3  # sliding speed at the last step (m/s); 0 while stuck
STATE_SLID_PATH = 4  # distance slid along the wall since the pad touched it (m): where it is on the roughness
STATE_CONTACT_AGE_S = 5  # rate-and-state contact age theta (s): grows while stuck, tends to D_c/v while sliding
N_PAD_STATE = 6

# -- pads: outputs, rewritten every physics step -----------------------------------------
OUT_NORMAL_FORCE = 0  # F_N on the cup wall (N)
OUT_TANGENT_FORCE = 1  # |F_t| (N)
OUT_SLIDING = 2  # 1.0 while the bristle is saturated and the pad slides
OUT_SLIDE_STEP = 3  # distance slid during this step (m)
OUT_AXIS_FORCE = 4  # force along the pad's sensor axis (the grasp axis tilted by beta) (N)
OUT_IN_CONTACT = 5  # 1.0 if the pad touches the wall
OUT_SLIDE_VZ = 6  # vertical sliding velocity of the cup past the pad (m/s), <0 downwards
OUT_GRIP_FORCE = 7  # force along the grasp axis: the pad's squeeze (N)
N_PAD_OUT = 8

# -- one sample's accumulator, summed over its physics steps -----------------------------
ACC_THUMB_AXIS_FORCE = 0  # sum of the thumb pad's force along its FSR's axis (N)
ACC_THUMB_NORMAL_FORCE = 1  # sum of the thumb pad's normal force (N)
ACC_MAX_SLIDE_STEP = 2  # largest distance any pad slid in one physics step (m)
ACC_THUMB_SLIDE_VZ = 3  # sum of the thumb pad's vertical sliding velocity (m/s)
ACC_MAX_NORMAL_FORCE = 4  # largest normal force on any pad (N)
ACC_THUMB_GRIP_FORCE = 5  # sum of the thumb pad's squeeze along the grasp axis (N)
N_ACC = 6

# -- model addresses (int64) -------------------------------------------------------------
(
    IDX_CUP_QPOS,  # the cup's free joint in qpos (position x, y, z, then quaternion w, x, y, z)
    IDX_CUP_DOF,  # ... and in qvel (linear, then angular in the body frame)
    IDX_THUMB_QPOS,  # the thumb slide in qpos
    IDX_THUMB_DOF,  # ... and in qvel, qfrc_applied
    IDX_CUP_BODY,  # the cup's body (body_mass, body_inertia)
    IDX_MOTOR,  # the motor's actuator (ctrl)
    IDX_SUBSTEPS,  # physics steps per sample
    IDX_MODEL_PTR,  # address of the MjModel struct (compiled path only)
    IDX_DATA_PTR,  # address of the MjData struct (compiled path only)
) = range(9)
N_IDX = 9

# -- the simulator's scalars (float64) ---------------------------------------------------
(
    SIM_TIME_S,  # the clock: end of the last sample (s)
    SIM_Z_REFERENCE,  # the cup's height when the grasp settled (m)
    SIM_SLID_TOTAL,  # distance slid since the grasp settled (m)
    SIM_DROP_M,  # how far the cup has moved down since then (m)
    SIM_ADDED_MASS_KG,  # liquid poured in so far (kg)
    SIM_CUP_MASS_KG,  # the empty cup's mass (kg)
    SIM_CUP_RADIUS_M,  # the cup's radius at its centre of mass (m)
    SIM_CUP_TAN_TAPER,  # tan of the wall's half-angle (0: straight)
    SIM_CUP_HALF_HEIGHT_M,  # half the cup's height (m): the pads touch the wall within it
    SIM_CUP_HEIGHT_M,  # the cup's height (m), for its inertia
    SIM_DT_S,  # physics timestep (s)
    SIM_SAMPLE_PERIOD_S,  # sensor sample period (s)
    SIM_DROP_DISTANCE_M,  # fallen this far through the grasp: dropped (m)
    SIM_CRUSH_LIMIT_N,  # a pad normal force beyond this crushes the cup (N)
    SIM_VOLTAGE_V,  # the motor's armature voltage, held over the period (V)
    SIM_POUR_SPEED_M_S,  # speed of the poured stream at the rim (m/s)
    SIM_EXTERNAL_FORCE_N,  # upward external force on the cup during this sample (N)
    SIM_FIRST_STEP,  # 1.0 on a sample's first physics step: the kernel clears the accumulator
    SIM_STRIKER_FORCE_N,  # the striker's downward force during this sample (N), applied at the hit point
    SIM_HIT_X_M,  # where the striker hits, in the cup's frame: along the grasp axis (m; thumb at -x) ...
    SIM_HIT_Z_M,  # ... and above the centre of mass (m)
    SIM_ROUGHNESS_STEP_M,  # spacing of the roughness profiles' points along the slid path (m)
) = range(22)
N_SIM = 22

# -- per-sample inputs, one row per sample (float64) -------------------------------------
SCHED_STRIKER_N, SCHED_POUR_KG_S, SCHED_SUPPORT_N = range(3)  # striker down, pour rate, hand's support up
N_SCHED = 3

# -- a period's controls (int64) ---------------------------------------------------------
PER_FIRST_SAMPLE, PER_N_SAMPLES, PER_READ_SENSOR = range(3)  # schedule row of sample 0; samples; 1: FSR and onsets
N_PER = 3

# -- a period's totals and last-sample values (float64) ----------------------------------
(
    OUTP_SAMPLES,  # samples simulated so far in this period
    OUTP_SLID_SUM,  # distance slid over them (m)
    OUTP_GRIP_SUM,  # sum of the thumb's squeeze over them (N)
    OUTP_DROPPED,  # 1.0 once the cup has dropped
    OUTP_CRUSHED,  # 1.0 once it has been crushed
    OUTP_TRUE_FORCE,  # last sample: load along the FSR's axis (N)
    OUTP_NORMAL_FORCE,  # last sample: thumb pad normal force (N)
    OUTP_SLIDE_VZ,  # last sample: thumb pad's vertical sliding velocity (m/s)
    OUTP_SLID,  # last sample: distance slid (m)
    OUTP_MAX_NORMAL,  # last sample: largest pad normal force (N)
    OUTP_STRIKER,  # last sample: the striker's force (N)
    OUTP_N_ONSETS,  # slip onsets written to the onsets buffer
    OUTP_GRIP_FORCE,  # last sample: the thumb's squeeze along the grasp axis (N)
) = range(13)
N_OUTP = 13

# advance_period's stop reasons.
PERIOD_DONE, PERIOD_TERMINATED, PERIOD_NEED_NOISE = 0, 1, 2

# -- the FSR's parameter and state vectors (envs.fsr) -------------------------------------
FSR_ACTUATION, FSR_SATURATION, FSR_KNEE, FSR_GAIN, FSR_HYSTERESIS, FSR_DRIFT, FSR_NOISE_ON, FSR_LSB, FSR_MAX_CODE = range(9)
N_FSR_PARAMS = 9
FSR_STATE_PLAY_N, FSR_STATE_ELAPSED_S, FSR_STATE_NOISE_INDEX = range(3)
N_FSR_STATE = 3

# -- the slip-onset tracker's state (envs.disturbances) ----------------------------------
ONSET_RUN_START_S, ONSET_RUN_DISTANCE_M, ONSET_REPORTED, ONSET_THRESHOLD_M = range(4)
N_ONSET_STATE = 4
