"""The pad-cup interface: silicone compliance, Stribeck friction and the FSR's load path.

Why this is not a MuJoCo contact
--------------------------------
MuJoCo's contacts are soft constraints whose stiffness is set in acceleration units,
so the force they make scales with the mass behind them.  A silicone pad is a spring in
series with that contact, and a light pad body between the two gives a local mode that
the constraint must out-run (timesteps of tens of microseconds), while a heavy pad adds
its mass to the cup's.  MuJoCo's friction is also a single coefficient that lets a held
object creep.  So the interface is an explicit, massless compliant contact of the
elasto-plastic ("bristle") kind, computed every physics step from the bodies' MuJoCo
state and applied back as forces; MuJoCo integrates the rigid bodies, the motor and
gravity.  Nothing here looks at a signal that a later estimator reads: the FSR force is
the load through the pad, whatever the dynamics make of it.

Per pad
-------
* The cup is a truncated cone (radius ``r0`` at its centre of mass, half-angle alpha; 0 is
  a straight wall).
  The pad is a point fixed to the thumb or to a finger; its penetration into the cone
  along the wall normal compresses the silicone: ``F_N = k_n*delta + c_n*d(delta)/dt``,
  never pulling.
* Tangentially, a bristle of stiffness ``k_t`` stretches with the relative motion while
  it sticks (no creep: a held cup stays put) and saturates at ``mu(v)*F_N`` when it
  slides, with the Stribeck law ``mu(v) = mu_k + (mu_s - mu_k) * exp(-(v/v_s)**2)``
  evaluated at the pad's *sliding* speed (zero while stuck), so static friction exceeds
  kinetic.
* The wall has a texture, asperities ``PAD_TEXTURE_WAVELENGTH`` apart: the friction limit
  is modulated by ``1 - PAD_FRICTION_RIPPLE * sin(2 pi path / wavelength)`` (down between
  asperities, up on them, nominal on average); the pad's place on it, ``path``, is
  the distance it has slid since it touched the wall.  A stuck pad stays where it is on
  the texture (its holding capacity depends on where it came to rest), and a sliding one
  runs over it, so the friction, and what the FSR reads of it, vibrates at
  ``v/wavelength`` only while the cup slips: this is where the slip's vibration comes
  from.  While the cup sticks the friction force is set by equilibrium, not by the
  texture, so a slip leaves no lasting offset.
* The FSR lies flat on the thumb's pulp, which faces the cup tilted up from the grasp
  axis by beta (``PAD_SENSOR_COS``/``PAD_SENSOR_SIN`` hold its cosine and sine), so it carries the pad's force along that tilted
  axis: ``H cos(beta) + f sin(beta)`` for the squeeze H along the grasp axis and the wall
  friction f (upwards on the cup).  That is how the cup's vertical ringing and the
  friction's changes while it slips reach the sensor.  On a tapered wall (half-angle a)
  the normal load adds its own share, ``N cos(beta - a) + f sin(beta - a)``.

The kernel is compiled with numba because it runs once per physics step (5 kHz).
"""

from __future__ import annotations

import math

import numba
import numpy as np

# Columns of the per-pad parameter array.
PAD_ANCHOR_X, PAD_ANCHOR_Y, PAD_ANCHOR_Z = 0, 1, 2  # pad point, world frame, thumb at q=0 (m)
PAD_ON_THUMB = 3  # 1.0 if the pad moves with the thumb slide, else 0.0
PAD_K_NORMAL = 4  # silicone normal stiffness (N/m)
PAD_K_TANGENT = 5  # silicone shear (bristle) stiffness (N/m)
PAD_C_NORMAL = 6  # normal damping (N*s/m)
PAD_C_TANGENT = 7  # shear damping (N*s/m)
PAD_MU_STATIC = 8  # static friction coefficient
PAD_MU_KINETIC = 9  # kinetic friction coefficient
PAD_STRIBECK_V = 10  # Stribeck velocity (m/s)
# The sensor's axis is tilted up from the horizontal grasp axis by beta; the kernel takes
# cos(beta) and sin(beta), not beta, because it runs 5000 times a second (a sixth of its
# time went on computing them).
PAD_SENSOR_COS = 11  # cos(beta)
PAD_SENSOR_SIN = 12  # sin(beta)
PAD_TEXTURE_WAVELENGTH = 13  # wall texture: spacing of its asperities along the sliding path (m)
PAD_FRICTION_RIPPLE = 14  # wall texture: relative dip of the friction coefficient between asperities
N_PAD_PARAMS = 15

# Columns of the per-pad state array (carried between physics steps).
STATE_BRISTLE_X, STATE_BRISTLE_Y, STATE_BRISTLE_Z = 0, 1, 2  # bristle stretch, world (m)
STATE_SLIDE_SPEED = 3  # sliding speed at the last step (m/s); 0 while stuck
STATE_SLID_PATH = 4  # distance slid along the wall since the pad touched it (m): the texture's phase
N_PAD_STATE = 5

# Columns of the per-pad output array (rewritten every physics step).
OUT_NORMAL_FORCE = 0  # F_N on the cup wall (N)
OUT_TANGENT_FORCE = 1  # |F_t| (N)
OUT_SLIDING = 2  # 1.0 while the bristle is saturated and the pad slides
OUT_SLIDE_STEP = 3  # distance slid during this step (m)
OUT_AXIS_FORCE = 4  # force along the pad's sensor axis (the grasp axis tilted by beta): what its FSR carries (N)
OUT_IN_CONTACT = 5  # 1.0 if the pad touches the wall
OUT_SLIDE_VZ = 6  # vertical sliding velocity of the cup past the pad (m/s), <0 downwards
OUT_GRIP_FORCE = 7  # force along the grasp axis: the pad's squeeze (N)
N_PAD_OUT = 8

# Per-sample accumulator (summed over a sample's physics steps; reset by the caller).
ACC_THUMB_AXIS_FORCE = 0  # sum of the thumb pad's force along its FSR's axis (N)
ACC_THUMB_NORMAL_FORCE = 1  # sum of the thumb pad's normal force (N)
ACC_MAX_SLIDE_STEP = 2  # largest distance any pad slid in one physics step (m)
ACC_THUMB_SLIDE_VZ = 3  # sum of the thumb pad's vertical sliding velocity (m/s)
ACC_MAX_NORMAL_FORCE = 4  # largest normal force on any pad (N)
ACC_THUMB_GRIP_FORCE = 5  # sum of the thumb pad's squeeze along the grasp axis (N)
N_ACC = 6

# Cup geometry vector.
CUP_RADIUS_M, CUP_TAN_TAPER, CUP_HALF_HEIGHT_M = 0, 1, 2


@numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
def interface_forces(qpos, qvel, addr, pads, cup, state, out, xfrc_cup, qfrc, external, acc, dt):  # pragma: no cover - jitted
    """Compute every pad's force for one physics step and apply it.

    ``addr`` = [cup qpos adr, cup dof adr, thumb qpos adr, thumb dof adr].  ``xfrc_cup`` (6,)
    is overwritten with the pads' force and torque on the cup (world frame, at its centre
    of mass) plus ``external[0]`` (N, upwards); ``qfrc[thumb dof]`` with the pads' force on
    the thumb slide.  ``acc`` (``N_ACC``,) accumulates the sample's sensor quantities; it is
    zeroed first when ``external[1]`` is 1 (the sample's first physics step), which the
    kernel then clears.  Doing all of it here keeps the per-step Python work to one call
    with arguments that never change.
    """
    cq = addr[0]
    cd = addr[1]
    q_thumb = qpos[addr[2]]
    v_thumb = qvel[addr[3]]
    px, py, pz = qpos[cq], qpos[cq + 1], qpos[cq + 2]
    w, x, y, z = qpos[cq + 3], qpos[cq + 4], qpos[cq + 5], qpos[cq + 6]
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    # Rotation matrix of the cup (body to world).
    r00 = 1 - 2 * (y * y + z * z)
    r01 = 2 * (x * y - w * z)
    r02 = 2 * (x * z + w * y)
    r10 = 2 * (x * y + w * z)
    r11 = 1 - 2 * (x * x + z * z)
    r12 = 2 * (y * z - w * x)
    r20 = 2 * (x * z - w * y)
    r21 = 2 * (y * z + w * x)
    r22 = 1 - 2 * (x * x + y * y)
    vx, vy, vz = qvel[cd], qvel[cd + 1], qvel[cd + 2]
    # Free-joint angular velocity is in the body frame; rotate it to world.
    bx, by, bz = qvel[cd + 3], qvel[cd + 4], qvel[cd + 5]
    wx = r00 * bx + r01 * by + r02 * bz
    wy = r10 * bx + r11 * by + r12 * bz
    wz = r20 * bx + r21 * by + r22 * bz

    r0 = cup[CUP_RADIUS_M]
    tan_a = cup[CUP_TAN_TAPER]
    half_h = cup[CUP_HALF_HEIGHT_M]
    cos_a = 1.0 / math.sqrt(1.0 + tan_a * tan_a)
    sin_a = tan_a * cos_a

    thumb_force = 0.0
    for k in range(6):
        xfrc_cup[k] = 0.0
    xfrc_cup[2] = external[0]
    if external[1] != 0.0:
        for k in range(acc.shape[0]):
            acc[k] = 0.0
        external[1] = 0.0
    for i in range(pads.shape[0]):
        on_thumb = pads[i, PAD_ON_THUMB]
        ax = pads[i, PAD_ANCHOR_X] + on_thumb * q_thumb
        ay = pads[i, PAD_ANCHOR_Y]
        az = pads[i, PAD_ANCHOR_Z]
        # Pad point relative to the cup's centre, in world and in cup coordinates.
        dx, dy, dz = ax - px, ay - py, az - pz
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
        # Keep the bristle in the (rotating) tangent plane, then stretch it.
        b_n = state[i, 0] * nx + state[i, 1] * ny + state[i, 2] * nz
        b_x = state[i, 0] - b_n * nx + tx * dt
        b_y = state[i, 1] - b_n * ny + ty * dt
        b_z = state[i, 2] - b_n * nz + tz * dt
        k_t = pads[i, PAD_K_TANGENT]
        mu_s = pads[i, PAD_MU_STATIC]
        mu_k = pads[i, PAD_MU_KINETIC]
        v_s = pads[i, PAD_STRIBECK_V]
        slide_prev = state[i, STATE_SLIDE_SPEED] / v_s
        # The friction limit, static and kinetic, dips between the wall's asperities; the
        # pad's place on the texture is the distance it has slid since it touched the wall.
        texture_phase = 2.0 * math.pi * state[i, STATE_SLID_PATH] / pads[i, PAD_TEXTURE_WAVELENGTH]
        ripple = 1.0 - pads[i, PAD_FRICTION_RIPPLE] * math.sin(texture_phase)
        limit = (mu_k + (mu_s - mu_k) * math.exp(-slide_prev * slide_prev)) * ripple * f_n
        b_len = math.sqrt(b_x * b_x + b_y * b_y + b_z * b_z)
        t_speed = math.sqrt(tx * tx + ty * ty + tz * tz)
        if k_t * b_len > limit:
            # Sliding: the bristle sits at the friction limit; the rest of the motion slips.
            scale = limit / (k_t * b_len)
            b_x, b_y, b_z = b_x * scale, b_y * scale, b_z * scale
            ft_x, ft_y, ft_z = k_t * b_x, k_t * b_y, k_t * b_z
            state[i, STATE_SLIDE_SPEED] = t_speed
            state[i, STATE_SLID_PATH] += t_speed * dt
            out[i, OUT_SLIDING] = 1.0
            out[i, OUT_SLIDE_STEP] = t_speed * dt
            out[i, OUT_SLIDE_VZ] = tz
            if t_speed * dt > acc[ACC_MAX_SLIDE_STEP]:
                acc[ACC_MAX_SLIDE_STEP] = t_speed * dt
        else:
            c_t = pads[i, PAD_C_TANGENT]
            ft_x, ft_y, ft_z = k_t * b_x + c_t * tx, k_t * b_y + c_t * ty, k_t * b_z + c_t * tz
            ft_len = math.sqrt(ft_x * ft_x + ft_y * ft_y + ft_z * ft_z)
            if ft_len > limit:
                scale = limit / ft_len
                ft_x, ft_y, ft_z = ft_x * scale, ft_y * scale, ft_z * scale
            state[i, STATE_SLIDE_SPEED] = 0.0
        state[i, 0], state[i, 1], state[i, 2] = b_x, b_y, b_z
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
    qfrc[addr[3]] = thumb_force
    acc[ACC_THUMB_AXIS_FORCE] += out[0, OUT_AXIS_FORCE]
    acc[ACC_THUMB_NORMAL_FORCE] += out[0, OUT_NORMAL_FORCE]
    acc[ACC_THUMB_SLIDE_VZ] += out[0, OUT_SLIDE_VZ]
    acc[ACC_THUMB_GRIP_FORCE] += out[0, OUT_GRIP_FORCE]


def new_pad_arrays(n_pads: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zeroed (params, state, out) arrays for ``n_pads`` pads."""
    return (
        np.zeros((n_pads, N_PAD_PARAMS)),
        np.zeros((n_pads, N_PAD_STATE)),
        np.zeros((n_pads, N_PAD_OUT)),
    )


def _load_mujoco_functions():
    """MuJoCo's own ``mj_step`` and ``mj_setConst`` for compiled code, from the library the
    bindings loaded (None, None if it cannot be found).

    Calling them from compiled code lets a whole policy period (each sample's physics
    steps with the pad forces, and a pour's mass change) run in one call instead of
    Python round trips.  They are bound by symbol name (numba's ``ExternalFunction``,
    resolved in the library loaded here), not as ctypes pointers, so the compiled period
    loop can be cached on disk like the kernel: compiling it took about a second per
    process.  Model and data are passed as their addresses (``MjModel._address``).
    """
    import glob
    import os

    import mujoco
    from llvmlite import binding

    if numba.config.DISABLE_JIT:  # an ExternalFunction called from Python does nothing: use the Python path
        return None, None
    folder = os.path.dirname(mujoco.__file__)
    candidates = sorted(glob.glob(os.path.join(folder, "libmujoco.so*")) + glob.glob(os.path.join(folder, "libmujoco*.dylib")) + glob.glob(os.path.join(folder, "mujoco.dll")))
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


# advance_period's stop reasons and its out vector.
PERIOD_DONE, PERIOD_TERMINATED, PERIOD_NEED_NOISE = 0, 1, 2
(
    OUTP_SAMPLES, OUTP_SLID_SUM, OUTP_GRIP_SUM, OUTP_DROPPED, OUTP_CRUSHED, OUTP_TRUE_FORCE, OUTP_NORMAL_FORCE,
    OUTP_SLIDE_VZ, OUTP_SLID, OUTP_MAX_NORMAL, OUTP_STRIKER, OUTP_N_ONSETS, OUTP_GRIP_FORCE,
) = range(13)
N_OUTP = 13
# sim_state vector: the simulator's clock, drop bookkeeping and the liquid poured in.
SIM_TIME_S, SIM_Z_REFERENCE, SIM_SLID_TOTAL, SIM_DROP_M, SIM_ADDED_MASS_KG = range(5)
N_SIM_STATE = 5


_MJ_STEP, _MJ_SETCONST = _load_mujoco_functions()
HAVE_COMPILED_SAMPLE = _MJ_STEP is not None

if HAVE_COMPILED_SAMPLE:
    from envs.disturbances import onset_update
    from envs.fsr import STATE_NOISE_INDEX, fsr_read

    @numba.njit(cache=True, nogil=True)
    def advance_sample(model_ptr, data_ptr, substeps, qpos, qvel, addr, pads, cup, state, out, xfrc_cup, qfrc, external, acc, dt):  # pragma: no cover - jitted
        """``substeps`` physics steps, each with the pad forces, entirely in compiled code."""
        for _ in range(substeps):
            interface_forces(qpos, qvel, addr, pads, cup, state, out, xfrc_cup, qfrc, external, acc, dt)
            _MJ_STEP(model_ptr, data_ptr)

    @numba.njit(cache=True, nogil=True)
    def advance_period(
        model_ptr, data_ptr, substeps, kernel_args, ctrl, motor, onsets_out, sim_state, cup_z_qpos, drop_distance_m,
        body_mass, body_inertia, cup_body, cup_radius_m, cup_height_m, qpos_scratch,
        cup_mass_kg, striker, pour, pour_speed_m_s, fsr_params, fsr_state, noise_block, history, history_index,
        onset_state, crush_limit_n, voltage, first_sample, n_samples, out,
    ):  # pragma: no cover - jitted
        """Up to ``n_samples`` sensor samples of one policy period, in compiled code.

        The arguments run from the simulator's constants (``HandSimulator`` passes them as
        one prebuilt tuple) through the cup's and the episode's to the period's own.

        Per sample, exactly as ``HandSimulator.step`` then the environment's sample
        bookkeeping do it in Python: the motor voltage and the striker's force, the
        physics steps with the pad forces, the FSR reading into the doubled ring buffer
        ``history`` (``history_index[0]`` its write position), slip-onset tracking, and the
        crush and drop checks; while liquid is poured in, the cup's mass and inertia grow
        and ``mj_setConst`` recomputes what depends on them (``HandSimulator._set_cup_mass``).
        Stops early, before simulating the sample, when the FSR's noise block is used up
        (Python draws the next one), and after a sample that ends the episode.
        Returns the stop reason; ``out`` holds the totals and the last sample's values.
        """
        qpos, qvel, addr, pads, cup, state, pad_out, xfrc_cup, qfrc, external, acc, dt = kernel_args
        h = history.shape[0] // 2
        noise_len = noise_block.shape[0]
        noise_on = fsr_params[6] != 0.0
        n_striker = striker.shape[0]
        done = int(out[OUTP_SAMPLES])
        while done < n_samples:
            k = first_sample + done
            s_n = striker[k] if k < n_striker else 0.0
            p_rate = pour[k] if k < n_striker else 0.0
            if noise_on and fsr_state[STATE_NOISE_INDEX] >= noise_len:
                return PERIOD_NEED_NOISE
            if p_rate > 0.0:
                sim_state[SIM_ADDED_MASS_KG] += p_rate * 1e-3
                mass = cup_mass_kg + sim_state[SIM_ADDED_MASS_KG]
                body_mass[cup_body] = mass
                i_axial = mass * cup_radius_m * cup_radius_m
                i_lateral = mass * (cup_radius_m * cup_radius_m / 2 + cup_height_m * cup_height_m / 12)
                body_inertia[cup_body, 0] = i_lateral
                body_inertia[cup_body, 1] = i_lateral
                body_inertia[cup_body, 2] = i_axial
                for j in range(qpos.shape[0]):  # mj_setConst resets qpos: keep the state
                    qpos_scratch[j] = qpos[j]
                _MJ_SETCONST(model_ptr, data_ptr)
                for j in range(qpos.shape[0]):
                    qpos[j] = qpos_scratch[j]
            t0 = sim_state[SIM_TIME_S]
            ctrl[motor] = voltage
            external[0] = 0.0 - s_n - p_rate * pour_speed_m_s
            external[1] = 1.0
            advance_sample(model_ptr, data_ptr, substeps, qpos, qvel, addr, pads, cup, state, pad_out, xfrc_cup, qfrc, external, acc, dt)
            true_force = max(0.0, acc[ACC_THUMB_AXIS_FORCE] / substeps)
            slid = acc[ACC_MAX_SLIDE_STEP] * substeps
            sim_state[SIM_SLID_TOTAL] += slid
            drop_m = sim_state[SIM_Z_REFERENCE] - qpos[cup_z_qpos]
            sim_state[SIM_DROP_M] = drop_m
            sim_state[SIM_TIME_S] = t0 + 1e-3
            value = fsr_read(fsr_params, fsr_state, noise_block, true_force, 1e-3)
            i = history_index[0]
            history[i] = value
            history[i + h] = value
            history_index[0] = (i + 1) % h
            onset = onset_update(onset_state, slid, t0)
            if onset == onset:
                onsets_out[int(out[OUTP_N_ONSETS])] = onset
                out[OUTP_N_ONSETS] += 1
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
            if acc[ACC_MAX_NORMAL_FORCE] > crush_limit_n:
                out[OUTP_CRUSHED] = 1.0
            if drop_m > drop_distance_m:
                out[OUTP_DROPPED] = 1.0
            if out[OUTP_CRUSHED] != 0.0 or out[OUTP_DROPPED] != 0.0:
                return PERIOD_TERMINATED
        return PERIOD_DONE

    def _flush_cache_if_callees_changed(*dispatchers) -> None:
        """numba keys a cached function on its own file's contents, but these loops also
        compile in ``fsr_read`` and ``onset_update`` from two other files: flush their
        cache when those files change, so an edit there cannot leave a stale loop behind
        (tests/test_compiled_sample.py would catch one: it compares with the Python path)."""
        import hashlib
        from pathlib import Path

        from envs import disturbances, fsr

        digest = hashlib.sha256(b"".join(Path(module.__file__).read_bytes() for module in (fsr, disturbances))).hexdigest()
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

    _flush_cache_if_callees_changed(advance_sample, advance_period)
