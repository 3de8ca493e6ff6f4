"""Model files that load without running code from them.

A pickle runs whatever its author put in it when it is read, and researchers share policy
folders. SB3 writes a model's non-JSON attributes (spaces, the policy class, schedules, the
policy's keyword arguments, training state) into the zip's ``data`` as cloudpickle blobs, and
its VecNormalize statistics and replay buffers as pickles. prosgrasp never unpickles them:

- ``load_model`` reads ``data`` as JSON and hands SB3 a ``custom_objects`` entry for every
  pickled key, so SB3 decodes none of them. Each is rebuilt from what the caller knows (the
  environment's spaces, the run's hyperparameters), from the algorithm (its policy and buffer
  classes), from the plain text SB3 writes beside each blob (``ConstantSchedule(val=0.2)``,
  ``activation_fn: "<class 'torch.nn.modules.activation.Tanh'>"``), or left to SB3's own set-up
  (training state, which a load with an environment resets anyway). A pickled key it cannot
  rebuild is refused in one line. The weights (``policy.pth``) are read by torch with
  ``weights_only=True``.
- VecNormalize statistics and replay buffers are ``.npz`` files, read with
  ``allow_pickle=False``; RNG states and episode statistics are JSON.
- A ``*.pkl`` (what rl_zoo3 and prosgrasp before 0.3 write) is read only with
  ``trust_pickle=True`` (``python -m eval --trust-pickle``), for files from a trusted source.
"""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

import numpy as np

# Attributes SB3 keeps for the next ``learn`` call: a load with an environment resets them
# (``force_reset``), and RecurrentPPO's set-up zeroes its LSTM states.
TRAINING_STATE_KEYS = ("_last_obs", "_last_episode_starts", "_last_original_obs", "ep_info_buffer", "ep_success_buffer", "_last_lstm_states")
# Buffer classes: None lets the algorithm's set-up pick its default, which is what prosgrasp trains with.
BUFFER_CLASS_KEYS = ("rollout_buffer_class", "replay_buffer_class")
SCHEDULE_KEYS = ("lr_schedule", "learning_rate", "clip_range", "clip_range_vf")
_NUMBER = r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|inf|nan)"
_TORCH_CLASS = re.compile(r"<class 'torch\.nn\.modules\.[a-z_.]+\.([A-Za-z0-9_]+)'>")
VECNORMALIZE_SCALARS = ("clip_obs", "clip_reward", "gamma", "epsilon", "norm_obs", "norm_reward")
# The running statistics of a VecNormalize file: what --init-from carries over.
STATISTICS_ARRAYS = tuple(f"{name}_{part}" for name in ("obs_rms", "ret_rms") for part in ("mean", "var", "count"))


class UnsafeFileError(ValueError):
    """A file that would run code (a pickle) or cannot be rebuilt without it, said in one line."""


def model_data(path: Path) -> dict:
    """The JSON ``data`` of an SB3 model zip, read without decoding any pickled entry."""
    try:
        with zipfile.ZipFile(path) as archive:
            return json.loads(archive.read("data"))
    except (OSError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise UnsafeFileError(f"{path} is not a loadable SB3 model zip ({type(exc).__name__})") from None


def pickled_keys(data: dict) -> list[str]:
    """The keys of ``data`` that SB3 wrote with cloudpickle."""
    return [key for key, value in data.items() if isinstance(value, dict) and ":serialized:" in value]


def saved_shape(data: dict, key: str) -> tuple[int, ...] | None:
    """The shape SB3 wrote in plain text beside a pickled Box space (``_shape``)."""
    shape = (data.get(key) or {}).get("_shape")
    return tuple(int(n) for n in shape) if isinstance(shape, list) else None


def _schedule(entry: dict):
    """A pickled schedule from the plain text SB3 writes beside it: ``FloatSchedule`` (its
    ``value_schedule`` as text), ``ConstantSchedule`` (``val``), ``LinearSchedule`` (``start``,
    ``end``, ``end_fraction``) or rl_zoo3's ``SimpleLinearSchedule`` (``initial_value``, the
    same as a LinearSchedule to 0 over the run); None for any other."""
    from stable_baselines3.common.utils import ConstantSchedule, FloatSchedule, LinearSchedule

    kind = str(entry.get(":type:", ""))
    if kind.endswith(".FloatSchedule'>"):
        text = str(entry.get("value_schedule", ""))
        constant = re.fullmatch(rf"ConstantSchedule\(val=({_NUMBER})\)", text)
        if constant:
            return FloatSchedule(ConstantSchedule(float(constant[1])))
        linear = re.fullmatch(rf"LinearSchedule\(start=({_NUMBER}), end=({_NUMBER}), end_fraction=({_NUMBER})\)", text)
        return FloatSchedule(LinearSchedule(*(float(linear[i]) for i in (1, 2, 3)))) if linear else None
    numbers = {name: value for name, value in entry.items() if isinstance(value, (int, float)) and not isinstance(value, bool)}
    if kind.endswith(".ConstantSchedule'>") and "val" in numbers:
        return ConstantSchedule(float(numbers["val"]))
    if kind.endswith(".LinearSchedule'>") and {"start", "end", "end_fraction"} <= set(numbers):
        return LinearSchedule(float(numbers["start"]), float(numbers["end"]), float(numbers["end_fraction"]))
    if kind == "<class 'rl_zoo3.utils.SimpleLinearSchedule'>" and "initial_value" in numbers:
        return LinearSchedule(float(numbers["initial_value"]), 0.0, 1.0)
    return None


def _policy_kwargs(entry: dict):
    """A pickled ``policy_kwargs`` dict from the plain text SB3 writes for each of its items;
    None where an item is not plain JSON or a ``torch.nn`` class."""
    import torch

    kwargs = {}
    for name, value in entry.items():
        if name.startswith(":"):
            continue
        match = _TORCH_CLASS.fullmatch(value) if isinstance(value, str) else None
        if match:
            cls = getattr(torch.nn, match[1], None)
            if not (isinstance(cls, type) and issubclass(cls, torch.nn.Module)):
                return None
            value = cls
        elif isinstance(value, str) and value.startswith("<"):
            return None  # some other object: not rebuilt
        kwargs[name] = value
    return kwargs


def custom_objects(algo_cls, data: dict, *, observation_space=None, action_space=None, hyperparams: dict | None = None, where: str = "model") -> dict:
    """A replacement for every pickled entry of ``data`` (see the module docstring), or an
    ``UnsafeFileError`` naming the first that cannot be rebuilt."""
    hyperparams = hyperparams or {}
    objects: dict = {}
    for key in pickled_keys(data):
        entry = data[key]
        if key in TRAINING_STATE_KEYS or key in BUFFER_CLASS_KEYS:
            objects[key] = None
        elif key in ("observation_space", "action_space"):
            space = observation_space if key == "observation_space" else action_space
            if space is None:
                raise UnsafeFileError(f"{where}: its {key} is a pickle and no environment was given to rebuild it")
            if saved_shape(data, key) != tuple(space.shape):
                raise UnsafeFileError(f"{where} has {key} of shape {saved_shape(data, key)}, the environment's is {tuple(space.shape)}")
            objects[key] = space
        elif key == "policy_class":
            objects[key] = _policy_class(algo_cls, data, where)
        elif key in SCHEDULE_KEYS:
            schedule = _schedule(entry)
            if schedule is None:
                raise UnsafeFileError(f"{where}: its {key} is a pickled schedule other than SB3's FloatSchedule, ConstantSchedule and LinearSchedule")
            objects[key] = schedule
        elif key == "policy_kwargs":
            kwargs = _policy_kwargs(entry)
            if kwargs is None:
                raise UnsafeFileError(f"{where}: its policy_kwargs hold an object other than plain values and torch.nn classes")
            objects[key] = kwargs
        elif key == "train_freq":
            objects[key] = hyperparams.get("train_freq", 1)  # only ``learn`` reads it; the set-up converts it
        elif key == "action_noise":
            objects[key] = None  # exploration noise: train.run sets it again from the run's configuration
        else:
            raise UnsafeFileError(f"{where}: its data entry {key!r} is a pickle that prosgrasp does not rebuild, so the model is not loaded")
    return objects


def _policy_class(algo_cls, data: dict, where: str):
    module = str(data["policy_class"].get("__module__", ""))
    for cls in dict.fromkeys(algo_cls.policy_aliases.values()):
        if cls.__module__ == module and cls.__doc__ == data["policy_class"].get("__doc__", cls.__doc__):
            return cls
    raise UnsafeFileError(f"{where}: its policy class (from {module or 'unknown'}) is none of {algo_cls.__name__}'s own policies")


def load_model(algo_cls, path: Path, *, env=None, observation_space=None, action_space=None, hyperparams: dict | None = None, trust_pickle: bool = False, **kwargs):
    """``algo_cls.load(path, ...)`` with every pickled entry replaced (``trust_pickle``: where an
    entry cannot be rebuilt, let SB3 decode the file's pickles, for a model from a trusted source)."""
    if env is not None:
        observation_space, action_space = env.observation_space, env.action_space
    try:
        objects = custom_objects(algo_cls, model_data(path), observation_space=observation_space, action_space=action_space, hyperparams=hyperparams, where=str(path))
    except UnsafeFileError:
        if not trust_pickle:
            raise
        objects = None
    return algo_cls.load(path, env=env, device="cpu", custom_objects=objects, **kwargs)


def save_vecnormalize(vec_normalize, path: Path) -> None:
    """VecNormalize's statistics and settings as ``.npz`` (written through a temporary name)."""
    arrays = {f"{name}_{part}": np.asarray(getattr(getattr(vec_normalize, name), part)) for name in ("obs_rms", "ret_rms") for part in ("mean", "var", "count")}
    arrays.update({name: np.asarray(getattr(vec_normalize, name)) for name in VECNORMALIZE_SCALARS})
    # The running returns (for reward normalisation); a VecNormalize read from a pickle has none.
    arrays["returns"] = np.asarray(vec_normalize.__dict__.get("returns", np.zeros(0)))
    _save_npz(path, arrays)


def read_npz(path: Path, required=()) -> dict[str, np.ndarray]:
    """The arrays of ``path`` (object arrays, which are pickles, refused), checked for ``required``."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in npz.files}
    except ValueError as exc:
        if "allow_pickle" in str(exc):
            raise UnsafeFileError(f"{path} holds a pickled object array; it is not loaded") from None
        raise UnsafeFileError(f"{path} is not a readable .npz ({str(exc).splitlines()[0][:80]})") from None
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise UnsafeFileError(f"{path} is missing or not a readable .npz ({type(exc).__name__})") from None
    missing = [name for name in required if name not in arrays]
    if missing:
        raise UnsafeFileError(f"{path} lacks {', '.join(missing)}")
    return arrays


def load_vecnormalize(path: Path, venv, *, trust_pickle: bool = False):
    """A ``VecNormalize`` around ``venv`` with the statistics of ``path`` (``.npz``; a ``.pkl``
    only with ``trust_pickle``)."""
    from stable_baselines3.common.vec_env import VecNormalize

    if path.suffix == ".pkl":
        if not trust_pickle:
            raise UnsafeFileError(f"{path} is a pickle, which runs code when read; pass --trust-pickle if its source is trusted")
        return VecNormalize.load(str(path), venv)
    arrays = read_npz(path, [*STATISTICS_ARRAYS, *VECNORMALIZE_SCALARS, "returns"])
    scalars = {name: arrays[name].item() for name in VECNORMALIZE_SCALARS}
    vec = VecNormalize(venv, norm_obs=bool(scalars["norm_obs"]), norm_reward=bool(scalars["norm_reward"]), clip_obs=float(scalars["clip_obs"]),
                       clip_reward=float(scalars["clip_reward"]), gamma=float(scalars["gamma"]), epsilon=float(scalars["epsilon"]))
    _set_statistics(vec, arrays, path)
    if arrays["returns"].shape == vec.returns.shape:
        vec.returns = arrays["returns"].astype(np.float64)
    return vec


def load_statistics(path: Path, vec) -> None:
    """Set the running observation and return statistics of the ``VecNormalize`` ``vec`` to
    those saved in ``path`` (``.npz``), keeping ``vec``'s own settings (clips, gamma): where a
    run starts from another run's model (``--init-from``)."""
    _set_statistics(vec, read_npz(path, STATISTICS_ARRAYS), path)


def _set_statistics(vec, arrays: dict, path: Path) -> None:
    if arrays["obs_rms_mean"].shape != vec.obs_rms.mean.shape:
        raise UnsafeFileError(f"{path} normalises shape {arrays['obs_rms_mean'].shape}, the environment observes {vec.obs_rms.mean.shape}")
    for name in ("obs_rms", "ret_rms"):
        rms = getattr(vec, name)
        rms.mean = arrays[f"{name}_mean"].astype(np.float64)
        rms.var = arrays[f"{name}_var"].astype(np.float64)
        rms.count = float(arrays[f"{name}_count"])


def save_replay_buffer(buffer, path: Path) -> None:
    """A replay buffer's arrays and write position as ``.npz``."""
    arrays = {name: value for name, value in vars(buffer).items() if isinstance(value, np.ndarray)}
    arrays["pos"], arrays["full"] = np.asarray(buffer.pos), np.asarray(buffer.full)
    _save_npz(path, arrays)


def load_replay_buffer(buffer, path: Path) -> None:
    """Fill ``buffer`` (the freshly set-up one of a loaded model) from ``path``."""
    arrays = read_npz(path, ["pos", "full"])
    for name, value in vars(buffer).copy().items():
        if isinstance(value, np.ndarray):
            saved = arrays.get(name)
            if saved is None or saved.shape != value.shape or saved.dtype != value.dtype:
                raise UnsafeFileError(f"{path}: {name} {'is missing' if saved is None else f'has shape {saved.shape} {saved.dtype}, the buffer {value.shape} {value.dtype}'}")
            setattr(buffer, name, saved.copy())
    buffer.pos, buffer.full = int(arrays["pos"]), bool(arrays["full"])


def _save_npz(path: Path, arrays: dict) -> None:
    from envs.cli import write_atomic

    write_atomic(path, lambda fh: np.savez(fh, **arrays), binary=True)


def rng_state_to_json(python_state, numpy_state, torch_state) -> dict:
    """Python's, numpy's legacy and torch's global RNG states as JSON values."""
    name, keys, pos, has_gauss, cached = numpy_state
    return {
        "python": [python_state[0], list(python_state[1]), python_state[2]],
        "numpy": [name, np.asarray(keys).tolist(), int(pos), int(has_gauss), float(cached)],
        "torch": torch_state.tolist(),
    }


def rng_state_from_json(state: dict):
    """The inverse of ``rng_state_to_json``: (python, numpy, torch) states to set."""
    import torch

    version, keys, gauss = state["python"]
    name, mt, pos, has_gauss, cached = state["numpy"]
    return (version, tuple(keys), gauss), (name, np.asarray(mt, dtype=np.uint32), pos, has_gauss, cached), torch.tensor(state["torch"], dtype=torch.uint8)
