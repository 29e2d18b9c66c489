"""Experiment files (analysis/experiments/*.yaml): methods x scenarios x seeds at a named budget,
trained with `lidarad train` and evaluated with `lidarad eval` at one or more test densities.

The schema (every key is checked; an unknown key, a wrong type or a bad value is an
ExperimentError that names the file, the line and the key, before anything runs):

    name: table2                      # [a-z0-9_]+, names the output folder
    description: "..."                # optional
    methods: [sac, ppo, ...]          # agents of `lidarad train --agent`, or idm-mobil (evaluated only);
                                      # an entry may be a mapping for a variant:
                                      #   {label: K5, agent: lidar-ad, set: {lidar_ad.arc.horizon: 5}}
    scenarios: [mixed, roundabout]    # names of scenarios/*.yaml, or paths to scenario files
    train_density: 0.2                # optional; default: each scenario's own
    test_densities: [0.1, 0.2, 0.3]   # optional; default: [train density]
    seeds: [1, 2, 3]                  # non-empty, integers >= 0
    budgets:                          # at least one; `default_budget` picks one when --budget is not given
      paper: {steps: 1000000, eval_every: 50000, eval_episodes: 20, test_episodes: 20}
      small: {steps: 20000, eval_every: 5000, eval_episodes: 20, test_episodes: 20}
      session: {steps: 3000, eval_every: 1500, eval_episodes: 5, test_episodes: 5, seeds: [1]}
                                      # a budget's own `seeds` (optional) replace the file's seeds for it
    default_budget: small
    configs: {sac: configs/cpu/sac.yaml}   # optional recipe file per agent; default
                                           # configs/cpu/<agent>.yaml when it exists, else built-in defaults
    table: {kind: overall, metrics: [RW, SR]}   # what analysis.table makes of it (analysis/tables.py)

Paths in the file are relative to the repository root.
"""
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import yaml

REPO = Path(__file__).resolve().parent.parent

LEARNED_AGENTS = ["sac", "ppo", "dreamerv3", "r2dreamer", "lidar-ad", "lidar-ad-no-dlir",
                  "lidar-ad-no-resact", "lidar-ad-no-rawm-emb", "lidar-ad-no-arc"]
RULE_BASED = ["idm-mobil"]
TABLE_KINDS = ["overall", "ablation", "horizon", "generalization", "curves"]
# metric name -> key of an evaluation summary (summary.json) and the factor it is shown with
METRICS = {"RW": ("reward", 1.0), "SR": ("success_rate", 100.0), "RC": ("route_completion", 100.0),
           "AS": ("average_speed_kmh", 1.0), "SD": ("steering_delta", 1.0), "LCD": ("acc_delta", 1.0),
           "nAUC": (None, 1.0)}


class ExperimentError(ValueError):
    """A bad experiment file: the message starts with FILE:LINE and names the key."""


@dataclass(frozen=True)
class Method:
    label: str                  # column / row name and folder name
    agent: str                  # lidarad train --agent, or idm-mobil
    config: Optional[str]       # recipe file (repository-relative) or None for built-in defaults
    overrides: Dict[str, object] = field(default_factory=dict)  # dotted agent option -> value

    @property
    def learned(self) -> bool:
        return self.agent != "idm-mobil"


@dataclass(frozen=True)
class Budget:
    name: str
    steps: int           # env steps of training
    eval_every: int      # env steps between evaluations during training (0 = at the end only)
    eval_episodes: int   # episodes per evaluation during training
    test_episodes: int   # episodes per final test evaluation (at each test density)
    seeds: Optional[Tuple[int, ...]] = None  # the budget's own seeds (None = the experiment's)


@dataclass(frozen=True)
class Experiment:
    file: str
    name: str
    description: str
    methods: List[Method]
    scenarios: List[str]          # scenario file paths
    train_density: Optional[float]
    test_densities: List[Optional[float]]
    seeds: List[int]
    budgets: Dict[str, Budget]
    default_budget: str
    table: Dict[str, object]

    def seeds_of(self, budget: Budget) -> List[int]:
        """The seeds a budget runs: its own when it lists them, else the experiment's."""
        return list(budget.seeds) if budget.seeds is not None else list(self.seeds)

    def budget(self, name: Optional[str]) -> Budget:
        name = name or self.default_budget
        if name not in self.budgets:
            raise ExperimentError(f"{self.file}: no budget '{name}' (the file has: {', '.join(self.budgets)})")
        return self.budgets[name]


def _err(path, node, msg):
    line = node.start_mark.line + 1 if node is not None else 0
    return ExperimentError(f"{path}:{line}: {msg}" if line else f"{path}: {msg}")


def _scalar(path, node, key, kind):
    """The value of a scalar node as `kind` (int, float, str, bool), or an ExperimentError."""
    if not isinstance(node, yaml.ScalarNode):
        raise _err(path, node, f"'{key}' must be a {kind.__name__}, got a {type(node).__name__[:-4].lower()}")
    value = yaml.safe_load(node.value) if node.style is None else node.value
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if kind is str and value is not None and not isinstance(value, str):
        value = str(node.value)
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise _err(path, node, f"'{key}' must be a {kind.__name__}, got {node.value!r}")
    return value


def _mapping(path, node, key, allowed):
    if not isinstance(node, yaml.MappingNode):
        raise _err(path, node, f"'{key}' must be a mapping")
    out = {}
    for k, v in node.value:
        name = k.value if isinstance(k, yaml.ScalarNode) else None
        if allowed is not None and name not in allowed:
            raise _err(path, k, f"unknown key '{name}' in {key} (allowed: {', '.join(allowed)})")
        if name in out:
            raise _err(path, k, f"key '{name}' given twice in {key}")
        out[name] = (k, v)
    return out


def _sequence(path, node, key):
    if not isinstance(node, yaml.SequenceNode):
        raise _err(path, node, f"'{key}' must be a list")
    if not node.value:
        raise _err(path, node, f"'{key}' must not be empty")
    return node.value


def _scenario_file(path, node, name):
    p = REPO / "scenarios" / f"{name}.yaml"
    if re.fullmatch(r"[a-z0-9_]+", name) and p.is_file():
        return str(p)
    q = (REPO / name) if not Path(name).is_absolute() else Path(name)
    if q.is_file():
        return str(q)
    known = sorted(f.stem for f in (REPO / "scenarios").glob("*.yaml"))
    raise _err(path, node, f"unknown scenario '{name}' in scenarios (a name of scenarios/*.yaml: {', '.join(known)}; or a file)")


def _method(path, node, configs):
    if isinstance(node, yaml.ScalarNode):
        label, agent, overrides, cfg_node = _scalar(path, node, "methods", str), None, {}, None
        agent = label
    else:
        m = _mapping(path, node, "methods", ["label", "agent", "config", "set"])
        if "agent" not in m:
            raise _err(path, node, "a method mapping needs 'agent'")
        agent = _scalar(path, m["agent"][1], "agent", str)
        label = _scalar(path, m["label"][1], "label", str) if "label" in m else agent
        overrides = {}
        if "set" in m:
            for k, (kn, vn) in _mapping(path, m["set"][1], "set", None).items():
                if not isinstance(vn, yaml.ScalarNode):
                    raise _err(path, vn, f"'set.{k}' must be a plain value")
                overrides[k] = yaml.safe_load(vn.value)
        cfg_node = m.get("config", (None, None))[1]
    if agent not in LEARNED_AGENTS + RULE_BASED:
        raise _err(path, node, f"unknown method '{agent}' in methods (expected one of: {', '.join(LEARNED_AGENTS + RULE_BASED)})")
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", label):
        raise _err(path, node, f"method label '{label}' must be [A-Za-z0-9_.-]+ (it names folders)")
    config = None
    if cfg_node is not None:
        config = _scalar(path, cfg_node, "config", str)
    elif agent in configs:
        config = configs[agent]
    elif (REPO / "configs" / "cpu" / f"{agent}.yaml").is_file():
        config = f"configs/cpu/{agent}.yaml"
    if config is not None and not (REPO / config).is_file():
        raise _err(path, cfg_node if cfg_node is not None else node, f"config file '{config}' not found")
    if agent == "idm-mobil" and (config is not None and cfg_node is not None or overrides):
        raise _err(path, node, "idm-mobil takes no config or set")
    return Method(label=label, agent=agent, config=config if agent != "idm-mobil" else None, overrides=overrides)


def load(path) -> Experiment:
    """Reads and checks an experiment file; raises ExperimentError naming file, line and key."""
    path = str(path)
    try:
        text = Path(path).read_text()
    except OSError as e:
        raise ExperimentError(f"{path}: cannot read ({e.strerror})")
    try:
        root = yaml.compose(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        raise ExperimentError(f"{path}:{mark.line + 1 if mark else 0}: malformed YAML: {getattr(e, 'problem', e)}")
    if root is None:
        raise ExperimentError(f"{path}: empty file (expected an experiment mapping)")
    keys = ["name", "description", "methods", "scenarios", "train_density", "test_densities", "seeds",
            "budgets", "default_budget", "configs", "table"]
    top = _mapping(path, root, "the experiment", keys)
    for required in ["name", "methods", "scenarios", "seeds", "budgets"]:
        if required not in top:
            raise _err(path, root, f"missing key '{required}'")
    name = _scalar(path, top["name"][1], "name", str)
    if not re.fullmatch(r"[a-z0-9_]+", name):
        raise _err(path, top["name"][1], f"'name' must be [a-z0-9_]+, got '{name}'")
    configs = {}
    if "configs" in top:
        for agent, (kn, vn) in _mapping(path, top["configs"][1], "configs", LEARNED_AGENTS).items():
            configs[agent] = _scalar(path, vn, f"configs.{agent}", str)
            if not (REPO / configs[agent]).is_file():
                raise _err(path, vn, f"config file '{configs[agent]}' not found (configs.{agent})")
    methods = [_method(path, n, configs) for n in _sequence(path, top["methods"][1], "methods")]
    labels = [m.label for m in methods]
    if len(set(labels)) != len(labels):
        raise _err(path, top["methods"][1], f"method labels must differ: {labels}")
    scenarios = [_scenario_file(path, n, _scalar(path, n, "scenarios", str))
                 for n in _sequence(path, top["scenarios"][1], "scenarios")]

    def density(node, key):
        d = _scalar(path, node, key, float)
        if not 0.0 <= d <= 1.0:
            raise _err(path, node, f"'{key}' must be in [0, 1], got {d}")
        return d

    train_density = density(top["train_density"][1], "train_density") if "train_density" in top else None
    test_densities = ([density(n, "test_densities") for n in _sequence(path, top["test_densities"][1], "test_densities")]
                      if "test_densities" in top else [train_density])
    def seed_list(node, key):
        out = []
        for n in _sequence(path, node, key):
            s = _scalar(path, n, key, int)
            if s < 0:
                raise _err(path, n, f"'{key}' must be integers >= 0, got {s}")
            out.append(s)
        if len(set(out)) != len(out):
            raise _err(path, node, f"'{key}' must differ: {out}")
        return out

    seeds = seed_list(top["seeds"][1], "seeds")
    budgets = {}
    for bname, (kn, vn) in _mapping(path, top["budgets"][1], "budgets", None).items():
        b = _mapping(path, vn, f"budgets.{bname}", ["steps", "eval_every", "eval_episodes", "test_episodes", "seeds"])
        if "steps" not in b:
            raise _err(path, vn, f"missing key 'steps' in budgets.{bname}")
        vals = {}
        for key, minimum, default in [("steps", 1, None), ("eval_every", 0, 0), ("eval_episodes", 1, 20),
                                      ("test_episodes", 1, 20)]:
            if key in b:
                v = _scalar(path, b[key][1], f"budgets.{bname}.{key}", int)
                if v < minimum:
                    raise _err(path, b[key][1], f"'budgets.{bname}.{key}' must be >= {minimum}, got {v}")
                vals[key] = v
            else:
                vals[key] = default
        budget_seeds = tuple(seed_list(b["seeds"][1], f"budgets.{bname}.seeds")) if "seeds" in b else None
        budgets[bname] = Budget(name=bname, seeds=budget_seeds, **vals)
    if not budgets:
        raise _err(path, top["budgets"][1], "'budgets' must not be empty")
    default_budget = (_scalar(path, top["default_budget"][1], "default_budget", str)
                      if "default_budget" in top else next(iter(budgets)))
    if default_budget not in budgets:
        raise _err(path, top["default_budget"][1], f"'default_budget' '{default_budget}' is not one of the budgets ({', '.join(budgets)})")
    table = {"kind": "overall", "metrics": ["RW", "SR"]}
    if "table" in top:
        t = _mapping(path, top["table"][1], "table", ["kind", "metrics"])
        if "kind" in t:
            table["kind"] = _scalar(path, t["kind"][1], "table.kind", str)
            if table["kind"] not in TABLE_KINDS:
                raise _err(path, t["kind"][1], f"unknown table kind '{table['kind']}' (expected one of: {', '.join(TABLE_KINDS)})")
        if "metrics" in t:
            table["metrics"] = [_scalar(path, n, "table.metrics", str) for n in _sequence(path, t["metrics"][1], "table.metrics")]
            for n, mname in zip(t["metrics"][1].value, table["metrics"]):
                if mname not in METRICS:
                    raise _err(path, n, f"unknown metric '{mname}' in table.metrics (expected: {', '.join(METRICS)})")
    description = _scalar(path, top["description"][1], "description", str) if "description" in top else ""
    return Experiment(file=path, name=name, description=description, methods=methods, scenarios=scenarios,
                      train_density=train_density, test_densities=test_densities, seeds=seeds, budgets=budgets,
                      default_budget=default_budget, table=table)


def load_for_command(path, budget_name):
    """(experiment, budget) for the analysis commands, or None once the error is printed (they
    then exit 2 with nothing started)."""
    try:
        e = load(path)
        return e, e.budget(budget_name)
    except ExperimentError as err:
        print(f"error: {err}", file=sys.stderr)
        return None
