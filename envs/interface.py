"""The pad-cup interface: silicone compliance, rate-and-state friction and the FSR's load path.

Why this is not a MuJoCo contact
--------------------------------
MuJoCo's contacts are soft constraints whose stiffness is set in acceleration units,
so the force they make scales with the mass behind them.  A silicone pad is a spring in
series with that contact, and a light pad body between the two gives a local mode that
the constraint must out-run (timesteps of tens of microseconds), while a heavy pad adds
its mass to the cup's.  MuJoCo's friction is also a single coefficient that lets a held
object creep (MuJoCo issue #3328).  So the interface is an explicit, massless compliant
contact of the elasto-plastic ("bristle") kind, computed every physics step from the
bodies' MuJoCo state and applied back as forces; MuJoCo integrates the rigid bodies, the
motor and gravity.  Nothing here looks at a signal that a later estimator reads: the FSR
force is the load through the pad, whatever the dynamics make of it.

Per pad
-------
* The cup is a truncated cone (radius ``r0`` at its centre of mass, half-angle alpha; 0 is
  a straight wall).  The pad is a point fixed to the thumb or to a finger; its
  penetration into the cone along the wall normal compresses the silicone:
  ``F_N = k_n*delta + c_n*d(delta)/dt``, never pulling.
* Tangentially, a bristle of stiffness ``k_t`` stretches with the relative motion while
  it sticks (no creep: a held cup stays put) and saturates at ``mu*(1 + eps)*F_N`` when it
  slides.
* ``mu`` is the Dieterich-Ruina rate-and-state law in the regularised form of Baumberger
  and Caroli (Adv. Phys. 55, 279, 2006):
  ``mu = mu0 + a*ln(1 + v/v0) + b*ln(1 + theta*v0/D_c)``, with ``v`` the pad's sliding
  speed at the last step (zero while stuck) and ``theta`` the contact's age, which follows
  the aging law ``d(theta)/dt = 1 - v*theta/D_c``: it grows while the pad sticks (static
  friction strengthens with hold time) and relaxes towards ``D_c/v`` over a slid distance
  ``D_c`` while it slides.  The update over a step is exact at the step's speed,
  ``theta <- D_c/v + (theta - D_c/v)*exp(-v*dt/D_c)``, since ``v*dt/D_c`` can exceed 1.
* ``eps`` is the wall's roughness: a stationary random fluctuation of the friction limit
  along the path the pad has slid since it touched the wall (an Ornstein-Uhlenbeck
  profile, drawn per trial: :func:`roughness_profiles`), so a sliding pad reads broadband
  friction noise and a resting one a constant.  No absolute position on the wall enters.
* The FSR lies flat on the thumb's pulp, its axis tilted up from the grasp axis by beta
  (``PAD_SENSOR_COS``/``PAD_SENSOR_SIN`` hold its cosine and sine), so it carries the pad's
  force along that axis: ``H cos(beta) + f sin(beta)`` for the squeeze H along the grasp
  axis and the wall force's vertical part f (upwards on the cup).
* The striker pushes down at a point of the cup's frame (``SIM_HIT_X_M``, ``SIM_HIT_Z_M``):
  off the axis its force carries a moment ``F*x`` that turns the cup in the grasp, so the
  pads' normal and friction forces respond through the dynamics.

The kernel is compiled with numba because it runs once per physics step (5 kHz).

One sample, one definition
--------------------------
:func:`advance_period` is the physics step: per 1 ms sample, the motor voltage and the
external forces (striker, pour, the experimenter's support), ``FRAME_SKIP`` physics
steps of the pad kernel and ``mj_step``, and, when the period reads its sensor, the FSR
reading into the history and the slip-onset tracking.  Its arrays are laid out in
:mod:`envs.layout`.  The compiled path runs it with MuJoCo's C ``mj_step`` bound by symbol;
:func:`reference_functions` runs the same source in the interpreter through the Python
bindings, with the same signature (``tests/test_compiled_sample.py`` checks that the two
agree bit for bit).
"""

from __future__ import annotations

import math
import types

import numba
import numpy as np

from envs.disturbances import onset_update
from envs.fsr import fsr_read
from envs.layout import (  # noqa: I001 - the names of every slot the kernel and the period read
    ACC_MAX_NORMAL_FORCE, ACC_MAX_SLIDE_STEP, ACC_THUMB_AXIS_FORCE, ACC_THUMB_GRIP_FORCE, ACC_THUMB_NORMAL_FORCE,
    ACC_THUMB_SLIDE_VZ, FSR_NOISE_ON, FSR_STATE_NOISE_INDEX, IDX_CUP_BODY, IDX_CUP_DOF, IDX_CUP_QPOS,
    IDX_DATA_PTR, IDX_MODEL_PTR, IDX_MOTOR, IDX_SUBSTEPS, IDX_THUMB_DOF, IDX_THUMB_QPOS, N_PAD_OUT, N_PAD_STATE,
    OUTP_CRUSHED, OUTP_DROPPED, OUTP_GRIP_FORCE, OUTP_GRIP_SUM, OUTP_MAX_NORMAL, OUTP_NORMAL_FORCE, OUTP_N_ONSETS,
    OUTP_SAMPLES, OUTP_SLID, OUTP_SLIDE_VZ, OUTP_SLID_SUM, OUTP_STRIKER, OUTP_TRUE_FORCE, OUT_AXIS_FORCE,
    OUT_GRIP_FORCE, OUT_IN_CONTACT, OUT_NORMAL_FORCE, OUT_SLIDE_STEP, OUT_SLIDE_VZ, OUT_SLIDING, OUT_TANGENT_FORCE,
    PAD_ANCHOR_X, PAD_ANCHOR_Y, PAD_ANCHOR_Z, PAD_C_NORMAL, PAD_C_TANGENT, PAD_K_NORMAL, PAD_K_TANGENT, PAD_MU0,
    PAD_ON_THUMB, PAD_RS_A, PAD_RS_B, PAD_RS_DC_M, PAD_RS_V0_M_S, PAD_SENSOR_COS, PAD_SENSOR_SIN, PERIOD_DONE,
    PERIOD_NEED_NOISE, PERIOD_TERMINATED, PER_FIRST_SAMPLE, PER_N_SAMPLES, PER_READ_SENSOR, SCHED_POUR_KG_S,
    SCHED_STRIKER_N, SCHED_SUPPORT_N, SIM_ADDED_MASS_KG, SIM_CRUSH_LIMIT_N, SIM_CUP_HALF_HEIGHT_M, SIM_CUP_HEIGHT_M,
    SIM_CUP_MASS_KG, SIM_CUP_RADIUS_M, SIM_CUP_TAN_TAPER, SIM_DROP_DISTANCE_M, SIM_DROP_M, SIM_DT_S,
    SIM_EXTERNAL_FORCE_N, SIM_FIRST_STEP, SIM_HIT_X_M, SIM_HIT_Z_M, SIM_POUR_SPEED_M_S, SIM_ROUGHNESS_STEP_M,
    SIM_SAMPLE_PERIOD_S, SIM_SLID_TOTAL, SIM_STRIKER_FORCE_N, SIM_TIME_S, SIM_VOLTAGE_V, SIM_Z_REFERENCE,
    STATE_CONTACT_AGE_S, STATE_SLIDE_SPEED, STATE_SLID_PATH,
)


@numba.njit(cache=True, nogil=True, inline="always")
def _rotation(qpos, cq):  # pragma: no cover - jitted
    """The cup's rotation matrix (body to world, row by row) from its free joint's quaternion."""
    w, x, y, z = qpos[cq + 3], qpos[cq + 4], qpos[cq + 5], qpos[cq + 6]
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return (
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
    )


@numba.njit(cache=True, nogil=True, inline="always")
def _roughness(profile, path_m, step_m):  # pragma: no cover - jitted
    """The wall's relative friction fluctuation at ``path_m`` along the pad's slid path: the
    trial's profile, sampled every ``step_m`` and interpolated linearly (wrapping round)."""
    n = profile.shape[0]
    u = path_m / step_m
    j = int(u)
    frac = u - j
    j %= n
    return profile[j] + frac * (profile[(j + 1) % n] - profile[j])


@numba.njit(cache=True, nogil=True, inline="always")
def contact_age_after(theta, v, dt, d_c):  # pragma: no cover - jitted
    """The rate-and-state contact age after ``dt`` at sliding speed ``v``: the aging law
    ``d(theta)/dt = 1 - v*theta/D_c`` solved exactly at constant ``v`` (Euler would not do:
    ``v*dt/D_c`` reaches 2 at 0.2 ms and 0.1 m/s)."""
    if v <= 0.0:
        return theta + dt
    steady = d_c / v
    return steady + (theta - steady) * math.exp(-v * dt / d_c)


@numba.njit(cache=True, nogil=True, inline="always")
def _bristle_friction(pad, state, out, acc, profile, f_n, nx, ny, nz, tx, ty, tz, dt, step_m):  # pragma: no cover - jitted
    """The pad's friction force on the cup for tangential slip velocity (tx, ty, tz): the
    bristle stretches while it sticks and saturates at the rate-and-state limit while it
    slides; then the contact age evolves over the step."""
    # Keep the bristle in the (rotating) tangent plane, then stretch it.
    b_n = state[0] * nx + state[1] * ny + state[2] * nz
    b_x = state[0] - b_n * nx + tx * dt
    b_y = state[1] - b_n * ny + ty * dt
    b_z = state[2] - b_n * nz + tz * dt
    k_t = pad[PAD_K_TANGENT]
    v0, d_c = pad[PAD_RS_V0_M_S], pad[PAD_RS_DC_M]
    theta = state[STATE_CONTACT_AGE_S]
    v_prev = state[STATE_SLIDE_SPEED]
    mu = pad[PAD_MU0] + pad[PAD_RS_B] * math.log1p(theta * v0 / d_c)
    if v_prev > 0.0:  # the direct effect; ln(1 + 0) = 0 while stuck
        mu += pad[PAD_RS_A] * math.log1p(v_prev / v0)
    limit = mu * (1.0 + _roughness(profile, state[STATE_SLID_PATH], step_m)) * f_n
    b_len = math.sqrt(b_x * b_x + b_y * b_y + b_z * b_z)
    t_speed = math.sqrt(tx * tx + ty * ty + tz * tz)
    if k_t * b_len > limit:
        # Sliding: the bristle sits at the friction limit; the rest of the motion slips.
        scale = limit / (k_t * b_len)
        b_x, b_y, b_z = b_x * scale, b_y * scale, b_z * scale
        ft_x, ft_y, ft_z = k_t * b_x, k_t * b_y, k_t * b_z
        state[STATE_SLIDE_SPEED] = t_speed
        state[STATE_SLID_PATH] += t_speed * dt
        out[OUT_SLIDING] = 1.0
        out[OUT_SLIDE_STEP] = t_speed * dt
        out[OUT_SLIDE_VZ] = tz
        if t_speed * dt > acc[ACC_MAX_SLIDE_STEP]:
            acc[ACC_MAX_SLIDE_STEP] = t_speed * dt
        state[STATE_CONTACT_AGE_S] = contact_age_after(theta, t_speed, dt, d_c)
    else:
        c_t = pad[PAD_C_TANGENT]
        ft_x, ft_y, ft_z = k_t * b_x + c_t * tx, k_t * b_y + c_t * ty, k_t * b_z + c_t * tz
        ft_len = math.sqrt(ft_x * ft_x + ft_y * ft_y + ft_z * ft_z)
        if ft_len > limit:
            scale = limit / ft_len
            ft_x, ft_y, ft_z = ft_x * scale, ft_y * scale, ft_z * scale
        state[STATE_SLIDE_SPEED] = 0.0
        state[STATE_CONTACT_AGE_S] = contact_age_after(theta, 0.0, dt, d_c)  # stuck: the contact ages
    state[0], state[1], state[2] = b_x, b_y, b_z
    return ft_x, ft_y, ft_z


@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def interface_forces(qpos, qvel, index, pads, sim, state, out, xfrc_cup, qfrc, acc, roughness):  # pragma: no cover - jitted
    """Compute every pad's force for one physics step and apply it.

    ``xfrc_cup`` (6,) is overwritten with the pads' force and torque on the cup (world
    frame, at its centre of mass) plus ``sim[SIM_EXTERNAL_FORCE_N]`` (upwards, at the centre
    of mass) and the striker's ``sim[SIM_STRIKER_FORCE_N]`` (downwards, at the hit point
    ``SIM_HIT_X_M``, ``SIM_HIT_Z_M`` of the cup's frame, so an off-axis hit turns the cup);
    ``qfrc[thumb dof]`` with the pads' force on the thumb slide.  ``acc`` accumulates the
    sample's sensor quantities; it is zeroed first when ``sim[SIM_FIRST_STEP]`` is 1, which
    the kernel then clears.
    """
    cq = index[IDX_CUP_QPOS]
    cd = index[IDX_CUP_DOF]
    q_thumb = qpos[index[IDX_THUMB_QPOS]]
    v_thumb = qvel[index[IDX_THUMB_DOF]]
    px, py, pz = qpos[cq], qpos[cq + 1], qpos[cq + 2]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _rotation(qpos, cq)
    vx, vy, vz = qvel[cd], qvel[cd + 1], qvel[cd + 2]
    # Free-joint angular velocity is in the body frame; rotate it to world.
    bx, by, bz = qvel[cd + 3], qvel[cd + 4], qvel[cd + 5]
    wx = r00 * bx + r01 * by + r02 * bz
    wy = r10 * bx + r11 * by + r12 * bz
    wz = r20 * bx + r21 * by + r22 * bz

    r0 = sim[SIM_CUP_RADIUS_M]
    tan_a = sim[SIM_CUP_TAN_TAPER]
    half_h = sim[SIM_CUP_HALF_HEIGHT_M]
    dt = sim[SIM_DT_S]
    step_m = sim[SIM_ROUGHNESS_STEP_M]
    cos_a = 1.0 / math.sqrt(1.0 + tan_a * tan_a)
    sin_a = tan_a * cos_a

    thumb_force = 0.0
    for k in range(6):
        xfrc_cup[k] = 0.0
    # The striker pushes down at its hit point, which turns with the cup.
    striker = sim[SIM_STRIKER_FORCE_N]
    hx_l, hz_l = sim[SIM_HIT_X_M], sim[SIM_HIT_Z_M]
    rx, ry = r00 * hx_l + r02 * hz_l, r10 * hx_l + r12 * hz_l
    xfrc_cup[2] = sim[SIM_EXTERNAL_FORCE_N] - striker
    xfrc_cup[3] = -ry * striker
    xfrc_cup[4] = rx * striker
    if sim[SIM_FIRST_STEP] != 0.0:
        for k in range(acc.shape[0]):
            acc[k] = 0.0
        sim[SIM_FIRST_STEP] = 0.0
    for i in range(pads.shape[0]):
        on_thumb = pads[i, PAD_ON_THUMB]
        # Pad point relative to the cup's centre, in world and in cup coordinates.
        dx, dy, dz = pads[i, PAD_ANCHOR_X] + on_thumb * q_thumb - px, pads[i, PAD_ANCHOR_Y] - py, pads[i, PAD_ANCHOR_Z] - pz
        lx = r00 * dx + r10 * dy + r20 * dz
        ly = r01 * dx + r11 * dy + r21 * dz
        lz = r02 * dx + r12 * dy + r22 * dz
        rho = math.sqrt(lx * lx + ly * ly)
        pen_radial = r0 + lz * tan_a - rho
        for k in range(N_PAD_OUT):
            out[i, k] = 0.0
        if abs(lz) > half_h or rho < 1e-9 or pen_radial <= 0.0:
            # Off the wall: the silicone relaxes, the bristle forgets.
            for k in range(N_PAD_STATE):
                state[i, k] = 0.0
            continue
        # Outward wall normal (cone leans outwards going up), to world.
        nlx, nly, nlz = cos_a * lx / rho, cos_a * ly / rho, -sin_a
        nx = r00 * nlx + r01 * nly + r02 * nlz
        ny = r10 * nlx + r11 * nly + r12 * nlz
        nz = r20 * nlx + r21 * nly + r22 * nlz
        delta = pen_radial * cos_a
        # Velocity of the cup's material point at the pad, relative to the pad.
        ux = vx + wy * dz - wz * dy - on_thumb * v_thumb
        uy = vy + wz * dx - wx * dz
        uz = vz + wx * dy - wy * dx
        delta_rate = ux * nx + uy * ny + uz * nz
        f_n = pads[i, PAD_K_NORMAL] * delta + pads[i, PAD_C_NORMAL] * delta_rate
        if f_n < 0.0:
            f_n = 0.0
        tx, ty, tz = ux - delta_rate * nx, uy - delta_rate * ny, uz - delta_rate * nz
        ft_x, ft_y, ft_z = _bristle_friction(pads[i], state[i], out[i], acc, roughness[i], f_n, nx, ny, nz, tx, ty, tz, dt, step_m)
        # Force on the cup: the wall is pushed inwards, friction resists the relative motion.
        fx = -f_n * nx - ft_x
        fy = -f_n * ny - ft_y
        fz = -f_n * nz - ft_z
        xfrc_cup[0] += fx
        xfrc_cup[1] += fy
        xfrc_cup[2] += fz
        xfrc_cup[3] += dy * fz - dz * fy
        xfrc_cup[4] += dz * fx - dx * fz
        xfrc_cup[5] += dx * fy - dy * fx
        thumb_force -= on_thumb * fx
        # The pad's grasp axis points from the pad towards the cup's axis, horizontally.
        hx, hy = -dx, -dy
        h_len = math.sqrt(hx * hx + hy * hy)
        out[i, OUT_NORMAL_FORCE] = f_n
        if f_n > acc[ACC_MAX_NORMAL_FORCE]:
            acc[ACC_MAX_NORMAL_FORCE] = f_n
        out[i, OUT_TANGENT_FORCE] = math.sqrt(ft_x * ft_x + ft_y * ft_y + ft_z * ft_z)
        # The FSR lies on the thumb's pulp, which faces the cup tilted up from the grasp axis.
        grip_force = (fx * hx + fy * hy) / h_len
        out[i, OUT_GRIP_FORCE] = grip_force
        out[i, OUT_AXIS_FORCE] = pads[i, PAD_SENSOR_COS] * grip_force + pads[i, PAD_SENSOR_SIN] * fz
        out[i, OUT_IN_CONTACT] = 1.0
    qfrc[index[IDX_THUMB_DOF]] = thumb_force
    acc[ACC_THUMB_AXIS_FORCE] += out[0, OUT_AXIS_FORCE]
    acc[ACC_THUMB_NORMAL_FORCE] += out[0, OUT_NORMAL_FORCE]
    acc[ACC_THUMB_SLIDE_VZ] += out[0, OUT_SLIDE_VZ]
    acc[ACC_THUMB_GRIP_FORCE] += out[0, OUT_GRIP_FORCE]


def _mujoco_library_functions():
    """MuJoCo's own ``mj_step`` and ``mj_setConst`` for compiled code, from the library the
    bindings loaded (None, None if it cannot be found, or without the JIT).

    They are bound by symbol name (numba's ``ExternalFunction``, resolved in the library
    loaded here), not as ctypes pointers, so the compiled period loop can be cached on disk
    like the kernel: compiling it took about a second per process.  Model and data are
    passed as their addresses (``MjModel._address``).
    """
    import glob
    import os

    import mujoco
    from llvmlite import binding

    if numba.config.DISABLE_JIT:  # an ExternalFunction called from Python does nothing
        return None, None
    folder = os.path.dirname(mujoco.__file__)
    patterns = ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
    candidates = sorted(path for pattern in patterns for path in glob.glob(os.path.join(folder, pattern)))
    if not candidates:
        return None, None
    try:
        binding.load_library_permanently(candidates[0])
    except RuntimeError:
        return None, None
    if not (binding.address_of_symbol("mj_step") and binding.address_of_symbol("mj_setConst")):
        return None, None
    signature = numba.types.void(numba.types.intp, numba.types.intp)
    return numba.types.ExternalFunction("mj_step", signature), numba.types.ExternalFunction("mj_setConst", signature)


_mj_step, _mj_setconst = _mujoco_library_functions()
HAVE_COMPILED_SAMPLE = _mj_step is not None


def set_cup_mass(mj, index, sim, mass):  # pragma: no cover - jitted where called from jitted code
    """The cup's mass and a thin-walled cylinder's inertia for it; ``mj_setConst``
    recomputes what depends on them but resets qpos on the way, so the state is kept."""
    qpos, body_mass, body_inertia, qpos_scratch = mj[0], mj[5], mj[6], mj[7]
    body = index[IDX_CUP_BODY]
    r, h = sim[SIM_CUP_RADIUS_M], sim[SIM_CUP_HEIGHT_M]
    body_mass[body] = mass
    i_axial = mass * r * r
    i_lateral = mass * (r * r / 2 + h * h / 12)
    body_inertia[body, 0] = i_lateral
    body_inertia[body, 1] = i_lateral
    body_inertia[body, 2] = i_axial
    for j in range(qpos.shape[0]):
        qpos_scratch[j] = qpos[j]
    _mj_setconst(index[IDX_MODEL_PTR], index[IDX_DATA_PTR])
    for j in range(qpos.shape[0]):
        qpos[j] = qpos_scratch[j]


def _read_sensor(sensor, out, true_force, slid, t0, dt_s):  # pragma: no cover - jitted where called from jitted code
    """The FSR's reading into the doubled ring buffer ``history`` (written twice so that the
    window is one slice) and the slip-onset tracking, for one sample."""
    fsr_params, fsr_state, noise_block, history, history_index, onset_state, onsets_out = sensor
    h = history.shape[0] // 2
    value = fsr_read(fsr_params, fsr_state, noise_block, true_force, dt_s)
    i = history_index[0]
    history[i] = value
    history[i + h] = value
    history_index[0] = (i + 1) % h
    onset = onset_update(onset_state, slid, t0)
    if onset == onset:  # not NaN: an onset was confirmed
        onsets_out[int(out[OUTP_N_ONSETS])] = onset
        out[OUTP_N_ONSETS] += 1


def advance_period(index, mj, contact, sim, schedule, sensor, period, out):  # pragma: no cover - jitted
    """Up to ``period[PER_N_SAMPLES]`` sensor samples, the physics step of every caller.

    index: model addresses (``IDX_*``); mj: MuJoCo's buffers ``(qpos, qvel, ctrl,
    xfrc_applied[cup], qfrc_applied, body_mass, body_inertia, qpos_scratch)``; contact:
    ``(pads, pad_state, pad_out, acc, roughness)`` (roughness: one profile per pad); sim: the simulator's scalars (``SIM_*``);
    schedule: per-sample inputs (``SCHED_*``), row ``PER_FIRST_SAMPLE`` + k for sample k
    (rows past its end are zero); sensor: ``(fsr_params, fsr_state, noise_block, history,
    history_index, onset_state, onsets_out)``, used when ``PER_READ_SENSOR`` is 1; out: the
    period's totals and last values (``OUTP_*``), counting on from ``OUTP_SAMPLES``.

    Per sample: while liquid is poured in the cup's mass and inertia grow; the motor
    voltage and the external force are set; ``IDX_SUBSTEPS`` physics steps of the pad
    kernel and ``mj_step``; the sensor quantities are averaged over the sample; the FSR is
    read; the crush and drop checks.  Stops before a sample when the FSR's noise block is
    used up (``PERIOD_NEED_NOISE``: the caller draws the next one and calls again), after a
    sample that crushed or dropped the cup (``PERIOD_TERMINATED``), else ``PERIOD_DONE``.
    """
    qpos, qvel, ctrl, xfrc_cup, qfrc = mj[0], mj[1], mj[2], mj[3], mj[4]
    pads, pad_state, pad_out, acc, roughness = contact
    fsr_params, fsr_state, noise_block = sensor[0], sensor[1], sensor[2]
    substeps = index[IDX_SUBSTEPS]
    cup_z = index[IDX_CUP_QPOS] + 2
    read_sensor = period[PER_READ_SENSOR] != 0
    noise_due = read_sensor and fsr_params[FSR_NOISE_ON] != 0.0
    n_schedule = schedule.shape[0]
    dt_s = sim[SIM_SAMPLE_PERIOD_S]
    done = int(out[OUTP_SAMPLES])
    while done < period[PER_N_SAMPLES]:
        k = period[PER_FIRST_SAMPLE] + done
        s_n, p_rate, support_n = 0.0, 0.0, 0.0
        if k < n_schedule:
            s_n, p_rate, support_n = schedule[k, SCHED_STRIKER_N], schedule[k, SCHED_POUR_KG_S], schedule[k, SCHED_SUPPORT_N]
        if noise_due and fsr_state[FSR_STATE_NOISE_INDEX] >= noise_block.shape[0]:
            return PERIOD_NEED_NOISE
        if p_rate > 0.0:
            sim[SIM_ADDED_MASS_KG] += p_rate * dt_s
            set_cup_mass(mj, index, sim, sim[SIM_CUP_MASS_KG] + sim[SIM_ADDED_MASS_KG])
        t0 = sim[SIM_TIME_S]
        ctrl[index[IDX_MOTOR]] = sim[SIM_VOLTAGE_V]
        sim[SIM_EXTERNAL_FORCE_N] = support_n - p_rate * sim[SIM_POUR_SPEED_M_S]
        sim[SIM_STRIKER_FORCE_N] = s_n
        sim[SIM_FIRST_STEP] = 1.0
        for _ in range(substeps):
            interface_forces(qpos, qvel, index, pads, sim, pad_state, pad_out, xfrc_cup, qfrc, acc, roughness)
            _mj_step(index[IDX_MODEL_PTR], index[IDX_DATA_PTR])
        # The sensor integrates over its sample period (the FSR's polymer and the ADC's
        # anti-alias filter are slower than the physics step).
        true_force = max(0.0, acc[ACC_THUMB_AXIS_FORCE] / substeps)
        slid = acc[ACC_MAX_SLIDE_STEP] * substeps
        sim[SIM_SLID_TOTAL] += slid
        drop_m = sim[SIM_Z_REFERENCE] - qpos[cup_z]
        sim[SIM_DROP_M] = drop_m
        sim[SIM_TIME_S] = t0 + dt_s
        if read_sensor:
            _read_sensor(sensor, out, true_force, slid, t0, dt_s)
        out[OUTP_SLID_SUM] += slid
        grip_force = acc[ACC_THUMB_GRIP_FORCE] / substeps
        out[OUTP_GRIP_SUM] += grip_force
        done += 1
        out[OUTP_SAMPLES] = done
        out[OUTP_TRUE_FORCE] = true_force
        out[OUTP_GRIP_FORCE] = grip_force
        out[OUTP_NORMAL_FORCE] = acc[ACC_THUMB_NORMAL_FORCE] / substeps
        out[OUTP_SLIDE_VZ] = acc[ACC_THUMB_SLIDE_VZ] / substeps
        out[OUTP_SLID] = slid
        out[OUTP_MAX_NORMAL] = acc[ACC_MAX_NORMAL_FORCE]
        out[OUTP_STRIKER] = s_n
        if acc[ACC_MAX_NORMAL_FORCE] > sim[SIM_CRUSH_LIMIT_N]:
            out[OUTP_CRUSHED] = 1.0
        if drop_m > sim[SIM_DROP_DISTANCE_M]:
            out[OUTP_DROPPED] = 1.0
        if out[OUTP_CRUSHED] != 0.0 or out[OUTP_DROPPED] != 0.0:
            return PERIOD_TERMINATED
    return PERIOD_DONE


# The Python source of the period and its helpers, before compilation: the reference runs it
# in the interpreter.
_PYTHON_SOURCE = {"set_cup_mass": set_cup_mass, "_read_sensor": _read_sensor, "advance_period": advance_period}


def reference_functions(model, data) -> dict:
    """``advance_period`` and ``set_cup_mass`` in the interpreter for one
    ``MjModel``/``MjData`` pair: the same source and signatures, with MuJoCo's ``mj_step``
    and ``mj_setConst`` called through the Python bindings (the addresses in ``index`` are
    not used).  For checking the compiled path, for Python callers of ``set_cup_mass``, and
    where the compiled path cannot run (no JIT, MuJoCo's library not found)."""
    import mujoco

    scope = dict(globals())
    scope["_mj_step"] = lambda model_ptr, data_ptr: mujoco.mj_step(model, data)
    scope["_mj_setconst"] = lambda model_ptr, data_ptr: mujoco.mj_setConst(model, data)
    for name, function in _PYTHON_SOURCE.items():
        scope[name] = types.FunctionType(function.__code__, scope, name)
    return {"advance_period": scope["advance_period"], "set_cup_mass": scope["set_cup_mass"]}


set_cup_mass = numba.njit(cache=True, nogil=True)(set_cup_mass)
_read_sensor = numba.njit(cache=True, nogil=True)(_read_sensor)
advance_period = numba.njit(cache=True, nogil=True)(advance_period)


def _flush_cache_if_callees_changed(*dispatchers) -> None:
    """numba keys a cached function on its own file's contents, but the period loop also
    compiles in ``fsr_read``, ``onset_update`` and the layout's constants from other files:
    flush its cache when those files change, so an edit there cannot leave a stale loop
    behind (tests/test_compiled_sample.py would catch one: it compares with the reference)."""
    import hashlib
    from pathlib import Path

    from envs import disturbances, fsr, layout

    digest = hashlib.sha256(b"".join(Path(m.__file__).read_bytes() for m in (fsr, disturbances, layout))).hexdigest()
    folder = getattr(getattr(dispatchers[0], "_cache", None), "_cache_path", None)
    if folder is None:
        return
    stamp = Path(folder) / "interface.period_callees.sha256"
    try:
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for dispatcher in dispatchers:
            dispatcher._cache.flush()
        stamp.write_text(digest)
    except OSError:  # a read-only cache: nothing there can be edited either
        pass


if HAVE_COMPILED_SAMPLE:
    _flush_cache_if_callees_changed(interface_forces, set_cup_mass, _read_sensor, advance_period)


def entry_point(dispatcher):
    """The compiled function behind a numba ``dispatcher`` that has compiled one signature,
    to call without numba's type dispatch; else the dispatcher itself.

    ``advance_period`` takes 24 arrays, and typing them costs more than unboxing them:
    ``python -m eval.bench`` times one call that runs no sample through each
    (``physics_parts``' ``step_call_dispatcher_s`` and ``step_call_entry_point_s``).  Safe only where every call passes the same types, as the
    simulator's preallocated arrays do: the entry point does not check them.
    """
    overloads = getattr(dispatcher, "overloads", None)
    if not overloads or len(overloads) != 1:
        return dispatcher
    return getattr(next(iter(overloads.values())), "entry_point", dispatcher)
