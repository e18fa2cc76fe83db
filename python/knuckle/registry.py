"""The registered environments: the shipped scenarios (models/, inside the package) in both worlds.

    env = knuckle.make("knuckle/FingerPinch-v0")              # no Gymnasium needed
    env = gymnasium.make("knuckle/FingerWrapMujoco-v0")       # with Gymnasium: registered on import

Each id's max_episode_steps is its scenario's planner.step_cap, where the environment itself
truncates, so Gymnasium's TimeLimit and the environment agree. Keyword arguments (world excepted)
go to FingerEnv: render_mode, render_size, strict_actions, overrides ({"finger.sigma": 0.1}).
The gripper (two fingers and an object) is not an environment: it runs with `knuckle episode`.
"""
import dataclasses

from ._paths import models_dir

NAMESPACE = "knuckle"
ENTRY_POINT = "knuckle.env:FingerEnv"
VECTOR_ENTRY_POINT = "knuckle.vector:VectorFingerEnv"

# id → (scenario file in models/, world)
ENVIRONMENTS = {
    "knuckle/FingerPinch-v0": ("pinch.yaml", "quasi_static"),
    "knuckle/FingerWrap-v0": ("wrap.yaml", "quasi_static"),
    "knuckle/FingerPinchMujoco-v0": ("pinch.yaml", "mujoco"),
    "knuckle/FingerWrapMujoco-v0": ("wrap.yaml", "mujoco"),
}


@dataclasses.dataclass(frozen=True)
class EnvSpec:
    """What knuckle.make records in env.spec without Gymnasium: the fields of gymnasium's EnvSpec
    that describe a registration (gymnasium.make gives its own EnvSpec)."""
    id: str
    entry_point: str
    kwargs: dict
    max_episode_steps: int
    reward_threshold: float = None
    nondeterministic: bool = False
    order_enforce: bool = True
    disable_env_checker: bool = False

    @property
    def namespace(self):
        return self.id.split("/")[0] if "/" in self.id else None

    @property
    def name(self):
        return self.id.split("/")[-1].rsplit("-v", 1)[0]

    @property
    def version(self):
        return int(self.id.rsplit("-v", 1)[1])

    def make(self, **kwargs):
        """A new environment of this spec, with `kwargs` over its own (as gymnasium's
        EnvSpec.make: the checker makes each render mode this way)."""
        own = {k: v for k, v in self.kwargs.items() if k not in ("scenario", "world")}
        return make(self.id, **dict(own, **kwargs))


def _specs():
    from . import load_scenario
    out = {}
    for env_id, (file, world) in ENVIRONMENTS.items():
        path = str(models_dir() / file)
        out[env_id] = EnvSpec(env_id, ENTRY_POINT, {"scenario": path, "world": world},
                              load_scenario(path).step_cap)
    return out


_SPECS = None


def specs():
    """Every registered id and its EnvSpec."""
    global _SPECS
    if _SPECS is None:
        _SPECS = _specs()
    return dict(_SPECS)


def make(env_id, **kwargs):
    """The environment registered as `env_id`, as gymnasium.make builds it but without Gymnasium's
    wrappers (the environment checks its own actions and truncates at the step cap itself)."""
    from . import InputError
    from .env import FingerEnv
    all_specs = specs()
    if env_id not in all_specs:
        raise InputError(f"knuckle.make: id: expected one of {', '.join(sorted(all_specs))}, got {env_id!r}")
    spec = all_specs[env_id]
    if "world" in kwargs or "scenario" in kwargs:
        raise InputError(f"knuckle.make: {env_id} fixes its scenario and world; build knuckle.FingerEnv(scenario, "
                         f"world=...) for another")
    env = FingerEnv(**spec.kwargs, **kwargs)
    env.spec = dataclasses.replace(spec, kwargs=dict(spec.kwargs, **kwargs))
    try:  # with Gymnasium, its own EnvSpec, which its wrappers and gymnasium.make(env.spec) take
        import gymnasium
        env.spec = dataclasses.replace(gymnasium.spec(env_id), kwargs=dict(spec.kwargs, **kwargs))
    except Exception:  # no Gymnasium, or the id is not registered there: knuckle's EnvSpec
        pass
    return env


def register_with_gymnasium():
    """Registers every id with Gymnasium, if it is importable (knuckle's import does this)."""
    try:
        import gymnasium
    except ImportError:
        return False
    try:
        all_specs = specs()
    except Exception as e:  # a package without its models: knuckle still imports, and says why
        import warnings
        warnings.warn(f"knuckle: its environments are not registered with Gymnasium: {e}")
        return False
    for env_id, spec in all_specs.items():
        if env_id not in gymnasium.registry:
            fields = dict(id=env_id, entry_point=spec.entry_point, kwargs=spec.kwargs,
                          max_episode_steps=spec.max_episode_steps)
            try:
                gymnasium.register(**fields, vector_entry_point=VECTOR_ENTRY_POINT)
            except TypeError:  # Gymnasium before 1.0 has no vector entry points
                gymnasium.register(**fields)
    return True
