#!/usr/bin/env python3
"""No input accepted with a wrong meaning: a malformed-input corpus for icub-sil and
icub-controller.

The corpus is generated from the shipped files and the programs' options:
  file cases    each file type (experiment, scenario, topology, fault scenario, robot
                configuration) from its shipped files: every field set to nan, inf, -inf, -1, 0,
                1e300, 1e-300, a word, a list, the ends of its range and just past them (a flag or
                a choice to its other values and to nonsense); and the file as a whole: empty,
                comments only, cut at half, a directory, a FIFO, /dev/null, /dev/zero, missing,
                over 1 MiB (and exactly 1 MiB), a NUL byte, no final newline, an anchor and an
                alias, a second document, a duplicate or unknown key, the wrong top level
  option cases  every option of every subcommand: nan, inf, -1, 0, huge, a word, empty, the
                range's ends, seeds -1, 2^64 - 1 and 2^64, a missing value, the option twice, an
                unknown option; two outputs naming one file, an output naming an input
Each case's expected outcome is computed here from the mutation and the formats' documented
rules (sim/scenario.hpp, hil/experiments/push_experiment.hpp, firmware_if/topology.hpp,
hil/sil/fault_scenario.hpp; the robot configuration's rules are the comments of the shipped
hil/runtime/robot.yaml), never recorded from a run:
  error   non-zero exit, no signal, a message naming the file and the field path
          ("experiment.push.duration_s") or the option ("--step-time")
  accept  exit 0 (or the run stopping at a known later refusal, for commands without a dump) and,
          where there is a configuration dump, the effective value equal to the one given:
          icub-controller print-config, interfaces and bus-load --json; icub-sil faults --list;
          icub-sil push-recovery / sim --print-config
Results: ok, crash (a signal, a sanitizer or std::terminate message), hang (the per-case
timeout), wrong (accepted with a wrong meaning: exit 0 or a later refusal where an error was
expected, or a dumped value other than the one given), unclear (an error that does not name the
file, the field or the option), refused (a valid input refused). A summary table per file type
and option group, then every failing case with its command and message.

Usage: malformed_inputs.py --sil EXE --controller EXE --source DIR [--workers N] [--timeout S]
                           [--only REGEX] [--list] [--keep]
Exit status: 0 every case ok (known failures aside), 1 a case failed, 77 PyYAML is missing.
"""

import argparse
import concurrent.futures
import copy
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional

try:
    import yaml
except ImportError:
    print("SKIP: PyYAML (python3-yaml) is not installed")
    sys.exit(77)

INF = math.inf
MIB = 1 << 20

# Cases that fail for a decision still open: listed and reported, not failing the test (none).
KNOWN_FAILURES: set = set()

# ------------------------------------------------------------------------------------------------
# YAML in and out. Files are read with PyYAML's BaseLoader (every scalar its text) and written
# back by emit(), so that a mutation's text reaches the reader exactly as written.


class Raw(str):
    """A value written verbatim: a mutation's text, possibly not a scalar ("[1, 2]")."""


class Pairs(list):
    """A map that may hold a key twice: a list of (key, value)."""

    def items(self):
        return iter(self)


PLAIN = re.compile(r"[A-Za-z0-9_.+-]+\Z")


def scalar(s):
    if isinstance(s, Raw):
        return str(s)
    if s == "":
        return '""'
    return s if PLAIN.match(s) and s != "-" else json.dumps(s)


def is_map(node):
    return isinstance(node, (dict, Pairs))


def flow(node):
    if is_map(node):
        return "{" + ", ".join(f"{scalar(k)}: {flow(v)}" for k, v in node.items()) + "}"
    if isinstance(node, list):
        return "[" + ", ".join(flow(v) for v in node) + "]"
    return scalar(node)


def emit(node, indent=0):
    pad, out = " " * indent, []
    for k, v in node.items():
        if is_map(v) and len(v) > 0:
            out.append(f"{pad}{scalar(k)}:\n" + emit(v, indent + 2))
        elif isinstance(v, list) and any(is_map(x) or isinstance(x, list) for x in v):
            out.append(f"{pad}{scalar(k)}:\n" + "".join(f"{pad}  - {flow(x)}\n" for x in v))
        else:
            out.append(f"{pad}{scalar(k)}: {flow(v)}\n")
    return "".join(out)


LOADER = getattr(yaml, "CBaseLoader", yaml.BaseLoader)  # libyaml's, when there: 10x faster


def load(text):
    return yaml.load(text, Loader=LOADER)


def dotted(path):
    s = ""
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else ("." if s else "") + p
    return s


def get(node, path):
    for p in path:
        node = node[p]
    return node


def replaced(root, path, value):
    """root with the value at path set: the maps and lists on the way copied (new maps created),
    the rest shared."""
    if not path:
        return value
    head = path[0]
    out = copy.copy(root)
    if isinstance(out, Pairs):
        out = Pairs(out)
    child = root[head] if (isinstance(head, int) or head in root) else {}
    out[head] = replaced(child, path[1:], value)
    return out


def leaves(node, path=()):
    """(path, value) of every scalar and every list of scalars (a vector) below node."""
    if is_map(node):
        for k, v in node.items():
            yield from leaves(v, path + (k,))
    elif isinstance(node, list):
        if all(not (is_map(x) or isinstance(x, list)) for x in node):
            yield path, node
        else:
            for i, v in enumerate(node):
                yield from leaves(v, path + (i,))
    else:
        yield path, node


# ------------------------------------------------------------------------------------------------
# Rules: what a field takes, and how the readers parse its text (yaml-cpp's conversions, the
# readers' ranges; the options' checks in hil/runtime/cli_checks.hpp).

REFUSED = object()
DECIMAL = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\Z")
INTEGER = re.compile(r"[-+]?\d+\Z")


@dataclass(frozen=True)
class Num:
    lo: float = -INF
    hi: float = INF
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False  # written as an integer
    whole: bool = False    # any number spelling, of a whole value

    def contains(self, x):
        if not math.isfinite(x) or (self.whole and x != math.floor(x)):
            return False
        if (x <= self.lo) if self.lo_open else (x < self.lo):
            return False
        return (x < self.hi) if self.hi_open else (x <= self.hi)


@dataclass(frozen=True)
class U64:
    pass


@dataclass(frozen=True)
class OneOf:
    """An integer of a few values (rate_hz): an integer in [lo, hi], then one of them."""
    values: tuple
    lo: int = 1
    hi: int = 1000000


@dataclass(frozen=True)
class Choice:
    options: tuple
    alternatives: bool = True  # the other options are cases (false: they change the file's shape)


@dataclass(frozen=True)
class Bool:
    pass


@dataclass(frozen=True)
class Text:
    names: Optional[tuple] = None  # the accepted names; None: any text


@dataclass(frozen=True)
class Vec:
    size: int
    elem: Num
    nonzero: bool = False


def parse(rule, text):
    """The value the reader makes of a scalar's text, or REFUSED."""
    if isinstance(text, (list, dict)) or text.startswith(("[", "{", "&", "*")):
        return REFUSED
    if isinstance(rule, Num):
        if rule.integer:
            if re.fullmatch(r"0x[0-9A-Fa-f]+", text):  # as yaml-cpp reads it (fault files' ids)
                x = int(text, 16)
            elif INTEGER.match(text) and -(2**63) <= int(text) < 2**63:
                x = int(text)  # decimal, "010" too (YAML 1.2: 0o10 is the octal spelling)
            else:
                return REFUSED
        else:
            if not DECIMAL.match(text):
                return REFUSED
            x = float(text)
        return x if rule.contains(x) else REFUSED
    if isinstance(rule, U64):
        return int(text) if re.fullmatch(r"\d+", text) and int(text) < 2**64 else REFUSED
    if isinstance(rule, OneOf):
        if not INTEGER.match(text) or not rule.lo <= int(text) <= rule.hi:
            return REFUSED
        return int(text) if int(text) in rule.values else REFUSED
    if isinstance(rule, Choice):
        return text if text in rule.options else REFUSED
    if isinstance(rule, Bool):
        return {"true": True, "false": False}.get(text, REFUSED)
    if isinstance(rule, Text):
        return text if rule.names is None or text in rule.names else REFUSED
    raise TypeError(rule)


def parse_vec(rule, items):
    if not isinstance(items, list) or len(items) != rule.size:
        return REFUSED
    values = [parse(rule.elem, x) for x in items]
    if REFUSED in values:
        return REFUSED
    if rule.nonzero and not math.sqrt(sum(v * v for v in values)) > 1e-9:
        return REFUSED
    return values


def parse_any(rule, value):
    return parse_vec(rule, value) if isinstance(rule, Vec) else parse(rule, value)


def fmt(x):
    """Text that reads back as the same number."""
    return str(x) if isinstance(x, int) else repr(x)


# The texts a numeric field is set to.
NUMBER_MUTATIONS = [("nan", ".nan"), ("inf", ".inf"), ("-inf", "-.inf"), ("-1", "-1"), ("0", "0"),
                    ("1e300", "1e300"), ("1e-300", "1e-300"), ("word", "abc"), ("list", "[1, 2]")]


def number_mutations(rule):
    """(name, text) of every mutation of a numeric field: the fixed ones, then the range's ends and
    the numbers just past them (ends at 0 are the fixed -1, 0, 1e-300)."""
    out = list(NUMBER_MUTATIONS)
    if isinstance(rule, U64):
        out += [("2^64-1", str(2**64 - 1)), ("2^64", str(2**64)), ("leading-zero", "010")]
    elif isinstance(rule, OneOf):
        out += [(f"value-{v}", str(v)) for v in rule.values] + [("fraction", "2.5"),
                                                                 ("other", str(rule.values[0] + 1))]
    elif rule.integer:
        out += [("fraction", "2.5"), ("leading-zero", "010")]
        for end, step in ((rule.lo, -1), (rule.hi, 1)):
            if math.isfinite(end):
                out += [(f"end-{int(end)}", str(int(end))),
                        (f"past-{int(end)}", str(int(end) + step))]
    else:
        if rule.whole:
            out += [("fraction", fmt(rule.lo + 0.5)), ("exponent", "1e5")]
        for end, toward in ((rule.lo, -INF), (rule.hi, INF)):
            if math.isfinite(end) and end != 0.0:
                out.append((f"end-{fmt(float(end))}", fmt(float(end))))
                out.append((f"past-{fmt(float(end))}", fmt(math.nextafter(end, toward))))
    seen, unique = set(), []
    for name, text in out:
        if text not in seen:
            seen.add(text)
            unique.append((name, text))
    return unique


def other_mutations(rule, current):
    """(name, text) for flags, choices and names."""
    if isinstance(rule, Bool):
        return [("flip", "false" if current == "true" else "true"), ("maybe", "maybe"),
                ("number", "2"), ("list", "[true]")]
    if isinstance(rule, Choice):
        alts = [(f"choice-{o}", o) for o in rule.options if o != current and rule.alternatives]
        return alts + [("bogus", "bogus_value"), ("list", f"[{current}]")]
    if isinstance(rule, Text):
        return ([("bogus", "bogus_name")] if rule.names else []) + [("list", "[a, b]")]
    return []


# ------------------------------------------------------------------------------------------------
# What a case expects and how its result is judged.


@dataclass
class Check:
    what: str            # the dumped field, for the report
    get: Callable        # dump -> value (KeyError, IndexError: missing)
    want: object         # bool, int, float, str, or a predicate with .__doc__
    tol: float = 0.0     # relative, for values converted on the way (deg, normalised vectors)


@dataclass
class Error:
    names: List[str]                           # each must be in the message
    any_of: List[str] = field(default_factory=list)  # one of these must be (field paths, options)


@dataclass
class Accept:
    dump: str  # yaml | busload | interfaces | faultlist | text | exit0 | rc01 | sentinel
    checks: List[Check] = field(default_factory=list)
    sentinel: str = ""  # a later refusal the run must reach instead of exit 0


def same(actual, want, tol):
    if callable(want):
        return bool(want(actual))
    if isinstance(want, bool):
        return str(actual).lower() == ("true" if want else "false")
    if isinstance(want, int):
        try:
            return int(str(actual)) == want
        except ValueError:
            return False
    if isinstance(want, float):
        try:
            a = float(actual)
        except (TypeError, ValueError):
            return False
        return a == want or (tol > 0 and abs(a - want) <= tol * max(1.0, abs(want)))
    return str(actual) == want


def yaml_check(path, want, tol=0.0):
    return Check(dotted(path), lambda d, p=tuple(path): get(d, p), want, tol)


# ------------------------------------------------------------------------------------------------
# The model's names and limits (model/generated/icub_model_data.hpp) and the robot configuration's
# rules (the comments of hil/runtime/robot.yaml, which print-config writes from the field lists).


@dataclass
class Model:
    joints: list
    limits: dict   # joint -> (lower, upper) rad
    bodies: list


def read_model(source):
    text = open(os.path.join(source, "model/generated/icub_model_data.hpp")).read()
    block = text[text.index("kJointLimits"):]
    limits, joints = {}, []
    for m in re.finditer(r"\{(-?[0-9.e+-]+), (-?[0-9.e+-]+), [^}]*\},\s*//\s*(\w+)", block):
        if m[3] in limits:
            break
        joints.append(m[3])
        limits[m[3]] = (float(m[1]), float(m[2]))
    bodies_block = text[text.index("kBodies[kNumBodies] = {"):text.index("kJointLimits")]
    bodies = re.findall(r'^\s*\{"(\w+)", "\w*", -?\d+,', bodies_block, re.M)
    return Model(joints, limits, bodies)


def rule_of_comment(rule_text, value):
    each = rule_text.startswith("each ")
    t = rule_text[5:] if each else rule_text
    m = re.fullmatch(r"a finite number(?: (>=|>|<=|<) (\S+)| in ([\[(])(\S+), (\S+)([\])]))?", t)
    rule = None
    if m:
        if m[1]:
            x = float(m[2])
            rule = {">": Num(x, INF, lo_open=True), ">=": Num(x, INF),
                    "<": Num(-INF, x, hi_open=True), "<=": Num(-INF, x)}[m[1]]
        elif m[3]:
            rule = Num(float(m[4]), float(m[5]), m[3] == "(", m[6] == ")")
        else:
            rule = Num()
    m = re.fullmatch(r"an integer in \[(-?\d+), (-?\d+)\]", t)
    if m:
        rule = Num(int(m[1]), int(m[2]), integer=True)
    if rule is not None and each:
        return Vec(len(load(value)), rule)
    if rule is not None:
        return rule
    if value in ("true", "false"):
        return Bool()
    m = re.fullmatch(r"(\w+(?:, \w+)*) or (\w+)", rule_text)
    if m:
        return Choice(tuple(m[1].split(", ")) + (m[2],))
    return Text()


def robot_rules(text):
    rules, stack = {}, []
    for line in text.splitlines():
        m = re.match(r"( *)([A-Za-z_]\w*):(.*)\Z", line)
        if not m:
            continue
        indent, key, rest = len(m[1]), m[2], m[3]
        while stack and stack[-1][0] >= indent:
            stack.pop()
        path = tuple(k for _, k in stack) + (key,)
        value, _, comment = rest.partition("  # ")
        if value.strip() == "":
            stack.append((indent, key))
            continue
        rule_text = comment.rsplit("; ", 1)[-1] if "; " in comment else ""
        rules[dotted(path)] = rule_of_comment(rule_text, value.strip())
    return rules


# ------------------------------------------------------------------------------------------------
# The file types: their bases, field rules, the rules relating fields, and the dump's checks.


class Flat(dict):
    """dotted path -> parsed value, of a (mutated) file."""

    def v(self, path, default=None):
        return self.get(path, default)


class FileType:
    name = ""
    stem_matters = False
    # Fields another file type's cases cover fully (the same reader): here nan only.
    covered = r"\Z."

    def generic(self, dpath):
        """A field's name for the cases' dedup: list indices (and also[i]) generalised."""
        return re.sub(r"^also\[\*\]\.", "", re.sub(r"\[\d+\]", "[*]", dpath))

    def __init__(self, ctx):
        self.ctx = ctx

    def rule(self, dpath):
        for pattern, rule in self.schema:
            if re.fullmatch(pattern, dpath):
                return rule
        return None

    def flat(self, node):
        out = Flat()
        for path, value in leaves(node):
            rule = self.rule(dotted(path))
            if rule is not None:
                out[dotted(path)] = parse_any(rule, value)
        return out

    def relations(self, node, flat):
        return []

    def checks(self, node, flat, paths, dump):
        return []


def plant_schema():
    """sim, sensors, mismatch, fall: the scenario reader's (sim/scenario.cpp), shared with the
    experiment files."""
    return [
        (r"sim\.period_s", Num(1e-4, 0.1)),
        (r"sim\.substeps", Num(1, 1000, integer=True)),
        (r"sim\.(gravity|contact_enabled)", Bool()),
        (r"sim\.contact\.(normal|tangential)_stiffness_Npm", Num(0, 1e9, lo_open=True)),
        (r"sim\.contact\.(normal|tangential)_damping_Nspm", Num(0, 1e7)),
        (r"sim\.contact\.friction_coefficient", Num(0, 10)),
        (r"sim\.joints\.damping_from_urdf", Bool()),
        (r"sim\.joints\.damping_Nmsprad", Num(0, 1e3)),
        (r"sim\.joints\.coulomb_Nm", Num(0, 1e3)),
        (r"sim\.joints\.coulomb_width_radps", Num(0, 1e3, lo_open=True)),
        (r"sim\.joints\.stop_stiffness_Nmprad", Num(0, 1e7)),
        (r"sim\.joints\.stop_damping_Nmsprad", Num(0, 1e5)),
        (r"sim\.joints\.actuator_time_constant_s", Num(0, 1)),
        (r"sensors\.seed", U64()),
        (r"sensors\.\w+\.noise_std", Num(0, 1e3)),
        (r"sensors\.\w+\.bias", Num(-1e3, 1e3)),
        (r"sensors\.\w+\.quantum", Num(0, 1e3)),
        (r"sensors\.ft_measure_direction", Choice(("child_to_parent", "parent_to_child"))),
        (r"sensors\.imu_heading_deg", Num(-360, 360)),
        (r"mismatch\.realistic_placeholders", Bool()),
        (r"mismatch\.(all|bodies\.\w+)\.(mass|inertia)_scale", Num(0.01, 100)),
        (r"fall\.min_base_height_m", Num(0, 2)),
        (r"fall\.max_tilt_deg", Num(0, 180, lo_open=True)),
        (r"fall\.touch_margin_m", Num(0, 1)),
    ]


DEG_TOL = 1e-12   # degrees stored as radians and printed back
UNIT_TOL = 1e-15  # a normalised direction


def plant_checks(model, flat, dpath, value):
    """The dump's lines for a field of the sim, sensors, mismatch or fall sections."""
    parts = tuple(int(p) if p.isdigit() else p for p in re.split(r"\.", dpath))
    if dpath == "sensors.imu_heading_deg":
        return [yaml_check(parts, float(value), DEG_TOL)]
    m = re.fullmatch(r"mismatch\.all\.(\w+)", dpath)
    if m:
        given = {b for b in model.bodies if f"mismatch.bodies.{b}.{m[1]}" in flat}
        return [yaml_check(("mismatch", "bodies", b, m[1]), float(value))
                for b in model.bodies if b not in given]
    if isinstance(value, list):
        return [yaml_check(parts + (i,), float(x)) for i, x in enumerate(value)]
    return [yaml_check(parts, value if isinstance(value, (bool, int, str)) else float(value))]


PUSHES = r"experiment\.pushes\[\d+\]\."  # an entry of experiment.pushes
TIMINGS = ("at_s", "after_one_foot_s", "after_trigger_s", "after_touchdown_s")


def with_pushes(node, entries):
    """The experiment with a pushes: list instead of its push:."""
    experiment = {k: v for k, v in node["experiment"].items() if k not in ("push", "pushes")}
    experiment["pushes"] = entries
    return dict(node, experiment=experiment)


class Experiment(FileType):
    name = "experiment"
    covered = r"(sim|sensors|mismatch|fall|controller)\..*"  # the scenario's, robot.yaml's readers

    def __init__(self, ctx):
        super().__init__(ctx)
        robot = ctx.robot_rules
        self.schema = plant_schema() + [
            (r"description", Text()),
            (r"experiment\.(one_foot_at_s|push\.after_one_foot_s)", Num(0, 60)),
            (r"experiment\.rate_hz", OneOf((100, 1000))),
            (r"experiment\.push\.j0_fraction", Num(0, 100)),
            (r"experiment\.push\.impulse_Ns", Num(0, 1e3)),
            (r"experiment\.push\.duration_s", Num(0, 10, lo_open=True)),
            (r"experiment\.push\.direction", Vec(2, Num(-1e3, 1e3), nonzero=True)),
            (r"experiment\.push\.link", Text(tuple(ctx.model.bodies) + ("l_sole", "r_sole",
                                                                          "imu_frame"))),
            (r"experiment\.push\.point_m", Vec(3, Num(-10, 10))),
            (PUSHES + r"(at_s|after_one_foot_s|after_trigger_s|after_touchdown_s)",
             Num(0, 3600)),
            (PUSHES + r"(trigger|touchdown)", Num(1, 100, integer=True)),
            (PUSHES + r"j0_fraction", Num(0, 100)),
            (PUSHES + r"impulse_Ns", Num(0, 1e3)),
            (PUSHES + r"duration_s", Num(0, 10, lo_open=True)),
            (PUSHES + r"direction", Vec(2, Num(-1e3, 1e3), nonzero=True)),
            (PUSHES + r"link", Text(tuple(ctx.model.bodies) + ("l_sole", "r_sole", "imu_frame"))),
            (PUSHES + r"point_m", Vec(3, Num(-10, 10))),
            (r"experiment\.stepping", Bool()),
            (r"experiment\.placement_model", Choice(("flip", "lip"))),
            (r"experiment\.step_time_s", Num(0.2, 2)),
            (r"experiment\.trigger_angular_momentum_gain", Num(0, 100)),
            (r"experiment\.gain_ramp_s", Num(0, 60)),
            (r"experiment\.settle_s", Num(3, 600)),
            (r"experiment\.max_duration_s", Num(0, 3600, lo_open=True)),
        ] + [(re.escape(k), r) for k, r in robot.items() if k.startswith("controller.")]
        paper = load(open(ctx.path("hil/experiments/scenarios/paper_push_recovery.yaml")).read())
        extended = copy.deepcopy(paper)
        extended["experiment"].update({"trigger_angular_momentum_gain": "1", "gain_ramp_s": "0"})
        extended.update({
            "sim": {"period_s": "0.001", "substeps": "4", "gravity": "true",
                    "contact_enabled": "true",
                    "contact": {"normal_stiffness_Npm": "100000", "normal_damping_Nspm": "1000",
                                "tangential_stiffness_Npm": "100000",
                                "tangential_damping_Nspm": "1000", "friction_coefficient": "1"},
                    "joints": {"damping_from_urdf": "true", "damping_Nmsprad": "0",
                               "coulomb_Nm": "0", "coulomb_width_radps": "0.01",
                               "stop_stiffness_Nmprad": "500", "stop_damping_Nmsprad": "5",
                               "actuator_time_constant_s": "0.002"}},
            "mismatch": {"realistic_placeholders": "false",
                         "all": {"mass_scale": "1", "inertia_scale": "1"},
                         "bodies": {"chest": {"mass_scale": "1.05", "inertia_scale": "1.1"}}},
            "fall": {"min_base_height_m": "0.3", "max_tilt_deg": "45", "touch_margin_m": "0.02"},
            "controller": {"momentum": {"com_kp_1ps2": "50"},
                           "estimator": {"contact_off_N": "5"},
                           "step": {"limits": {"max_step_length_m": "0.3"}}},
        })
        extended["sensors"].update({"ft_measure_direction": "child_to_parent",
                                    "imu_heading_deg": "0",
                                    "encoder_rad": {"noise_std": "0", "bias": "0",
                                                    "quantum": "9.5874e-05"}})
        impulse = copy.deepcopy(paper)
        del impulse["experiment"]["push"]["j0_fraction"]
        impulse["experiment"]["push"]["impulse_Ns"] = "4.4"
        impulse["experiment"]["rate_hz"] = "100"
        # Several pushes, one of each timing (hil/experiments/push_experiment.hpp).
        pushes = with_pushes(paper, [
            {"after_one_foot_s": "1.35", "j0_fraction": "1.8", "duration_s": "0.1",
             "direction": ["0.0", "-1.0"], "link": "chest", "point_m": ["0.0", "0.0", "0.0"]},
            {"at_s": "0.25", "impulse_Ns": "2", "duration_s": "0.2", "direction": ["1", "0"],
             "link": "imu_frame", "point_m": ["0.01", "0.02", "0.03"]},
            {"after_trigger_s": "0.2", "trigger": "1", "impulse_Ns": "1"},
            {"after_touchdown_s": "1", "touchdown": "1", "impulse_Ns": "3"}])
        self.bases = [("paper_push_recovery", paper, True), ("extended", extended, False),
                      ("impulse_100hz", impulse, False), ("pushes", pushes, False)]

    def controller_values(self, flat):
        """The controller the experiment runs: robot.yaml's fields, the controller: section's,
        then the experiment's own (hil/experiments/push_experiment.cpp)."""
        c = {k: parse_any(r, get(self.ctx.robot_base, tuple(k.split(".")))) for k, r in
             self.ctx.robot_rules.items() if k.startswith("controller.")}
        c["controller.gain_ramp_s"] = 0.0
        c.update({k: v for k, v in flat.items() if k.startswith("controller.")})
        period = 0.01 if flat.v("experiment.rate_hz", 1000) == 100 else 0.001
        c["controller.period_s"] = c["controller.estimator.period_s"] = period
        for own, mirrored in self.MIRRORS:
            if own in flat:
                c[mirrored] = flat[own]
        return c

    MIRRORS = [("experiment.stepping", "controller.step.enabled"),
               ("experiment.placement_model", "controller.step.model"),
               ("experiment.step_time_s", "controller.step.swing.step_time_s"),
               ("experiment.trigger_angular_momentum_gain",
                "controller.step.trigger_angular_momentum_gain"),
               ("experiment.gain_ramp_s", "controller.gain_ramp_s")]

    @staticmethod
    def sim_checks(flat):
        """The plant the run steps: at 100 Hz the loop's 0.01 s in 40 sub-steps (0.25 ms, the
        1000 Hz profile's; hil/experiments/push_runner.cpp), whatever the file says."""
        if flat.v("experiment.rate_hz", 1000) == 100:
            return [yaml_check(("sim", "period_s"), 0.01), yaml_check(("sim", "substeps"), 40)]
        return [yaml_check(("sim", "period_s"), 0.001)]

    def relations(self, node, flat):
        bad = []
        if "experiment.push.j0_fraction" in flat and "experiment.push.impulse_Ns" in flat:
            bad.append("experiment.push")  # "found both j0_fraction and impulse_Ns"
        section = "controller" in node
        if section:
            c = self.controller_values(flat)
            for own, mirrored in self.MIRRORS:
                if own in flat and mirrored in flat:
                    bad.append(mirrored)
            for p in ("controller.period_s", "controller.estimator.period_s"):
                if p in flat and flat[p] != c[p]:
                    bad.append(p)
            bad += controller_relations(c)
        # The plant steps once a controller period (hil/sil/can_loop.cpp refuses another period at
        # the run; in process it would run the physics at another rate).
        period = 0.01 if flat.v("experiment.rate_hz", 1000) == 100 else 0.001
        if flat.v("sim.period_s", period) != period:
            bad.append("sim.period_s")
        dt = flat.v("sim.period_s", 0.001) / flat.v("sim.substeps", 4)
        ramp = flat.v("experiment.gain_ramp_s", flat.v("controller.gain_ramp_s", 0.0))
        start = max(flat.v("experiment.one_foot_at_s", 0.5), ramp)  # one-foot at the earliest
        # Each push applied whole: a sub-step long, over by the run's end at its earliest (an
        # event-relative one's event at the start).
        entries = [("experiment.push", "after_one_foot_s")]
        if "pushes" in node.get("experiment", {}):
            entries = []
            for i, entry in enumerate(node["experiment"]["pushes"]):
                timing = next(k for k in TIMINGS if k in entry)
                entries.append((f"experiment.pushes[{i}]", timing))
        for push, timing in entries:
            if f"{push}.j0_fraction" in flat and f"{push}.impulse_Ns" in flat and push != (
                    "experiment.push"):
                bad.append(push)  # "found both j0_fraction and impulse_Ns"
            duration = flat.v(f"{push}.duration_s", 0.1)
            if duration < dt:
                bad.append(f"{push}.duration_s")
            delay = flat.v(f"{push}.{timing}", 1.35)
            end = (start if timing == "after_one_foot_s" else 0.0) + delay + duration
            if end > flat.v("experiment.max_duration_s", 30.0):
                bad.append("experiment.max_duration_s")
        return bad

    def checks(self, node, flat, paths, dump):
        if dump != "yaml":
            return []
        out = []
        c = self.controller_values(flat)
        for path in paths:
            d = dotted(path[:-1]) if isinstance(path[-1], int) else dotted(path)
            value = flat[d]
            if d in ("experiment.push.j0_fraction", "experiment.push.impulse_Ns"):
                if value > 0:
                    out.append(yaml_check(tuple(d.split(".")), float(value)))
                else:  # no push: written as either key
                    push = lambda x: x["experiment"]["push"]
                    out.append(Check("experiment.push impulse", lambda x: push(x).get(
                        "j0_fraction", push(x).get("impulse_Ns")), 0.0))
            elif d == "experiment.push.direction":
                n = math.hypot(*value)
                out += [yaml_check(("experiment", "push", "direction", i), x / n, UNIT_TOL)
                        for i, x in enumerate(value)]
            elif d == "experiment.push.point_m":
                out += [yaml_check(("experiment", "push", "point_m", i), float(x))
                        for i, x in enumerate(value)]
            elif re.fullmatch(PUSHES + r"\w+", d):
                i, key = re.fullmatch(r"experiment\.pushes\[(\d+)\]\.(\w+)", d).groups()
                at = ("experiment", "pushes", int(i))
                if key in ("j0_fraction", "impulse_Ns") and value == 0:  # no push: either key
                    out.append(Check(f"{dotted(at)} impulse", lambda x, at=at: get(x, at).get(
                        "j0_fraction", get(x, at).get("impulse_Ns")), 0.0))
                elif key == "direction":
                    n = math.hypot(*value)
                    out += [yaml_check(at + (key, k), x / n, UNIT_TOL)
                            for k, x in enumerate(value)]
                elif key == "point_m":
                    out += [yaml_check(at + (key, k), float(x)) for k, x in enumerate(value)]
                else:
                    out.append(yaml_check(at + (key,), value if isinstance(value, (int, str))
                                          else float(value)))
            elif d == "experiment.rate_hz":
                out += self.sim_checks(flat) + [yaml_check(("experiment", "rate_hz"), value),
                        yaml_check(("controller", "period_s"), c["controller.period_s"]),
                        yaml_check(("controller", "estimator", "period_s"),
                                   c["controller.estimator.period_s"])]
            elif d.startswith("experiment."):
                out.append(yaml_check(tuple(d.split(".")), value if isinstance(value, (bool, str))
                                      else float(value)))
                for own, mirrored in self.MIRRORS:
                    if own == d:
                        out.append(yaml_check(tuple(mirrored.split(".")), out[-1].want))
            elif d.startswith("controller."):
                out += robot_checks(d, value)
            elif d == "description":
                out.append(yaml_check(("description",), value))
            else:
                out += plant_checks(self.ctx.model, flat, d, value)
        return out


class Scenario(FileType):
    name = "scenario"

    def __init__(self, ctx):
        super().__init__(ctx)
        deg = math.pi / 180.0
        joints = [(rf"initial\.joints_deg\.{j}",
                   Num(max(-360.0, lo / deg), min(360.0, hi / deg)))
                  for j, (lo, hi) in ctx.model.limits.items()]
        links = tuple(ctx.model.bodies) + ("l_sole", "r_sole", "l_foot_ft", "r_foot_ft",
                                           "l_leg_ft", "r_leg_ft", "imu_frame")
        self.schema = plant_schema() + joints + [
            (r"description", Text()),
            (r"duration_s", Num(0, 3600, lo_open=True)),
            (r"initial\.(standing|settled)", Bool()),
            (r"initial\.drop_height_m", Num(0, 1)),
            (r"initial\.base_(position_m|rpy_deg)", Vec(3, Num(-360, 360))),
            (r"posture_hold\.kp_Nmprad", Num(0, 1e5)),
            (r"posture_hold\.kd_Nmsprad", Num(0, 1e4)),
            (r"posture_hold\.gravity_compensation", Choice(("live", "frozen", "off"))),
            (r"pushes\[\d+\]\.link", Text(links)),
            (r"pushes\[\d+\]\.point_m", Vec(3, Num(-10, 10))),
            (r"pushes\[\d+\]\.direction", Vec(3, Num(-1e3, 1e3), nonzero=True)),
            (r"pushes\[\d+\]\.force_N", Num(0, 1e4)),
            (r"pushes\[\d+\]\.impulse_Ns", Num(0, 1e3)),
            (r"pushes\[\d+\]\.start_s", Num(0, 3600)),
            (r"pushes\[\d+\]\.duration_s", Num(0, 10, lo_open=True)),
        ]
        shipped = [(n, load(open(ctx.path(f"sim/scenarios/{n}.yaml")).read()), True)
                   for n in ("standing", "drop_5cm", "push_lateral")]
        extended = copy.deepcopy(shipped[0][1])
        extended["sim"].update({
            "gravity": "true", "contact_enabled": "true",
            "contact": {"normal_stiffness_Npm": "100000", "normal_damping_Nspm": "1000",
                        "tangential_stiffness_Npm": "100000", "tangential_damping_Nspm": "1000",
                        "friction_coefficient": "1"},
            "joints": {"damping_from_urdf": "true", "damping_Nmsprad": "0", "coulomb_Nm": "0",
                       "coulomb_width_radps": "0.01", "stop_stiffness_Nmprad": "500",
                       "stop_damping_Nmsprad": "5", "actuator_time_constant_s": "0.002"}})
        extended["initial"].update({"joints_deg": {"l_knee": "-20", "r_elbow": "30"},
                                    "drop_height_m": "0"})
        extended["pushes"] = [
            {"link": "chest", "point_m": ["0", "0", "0.1"], "direction": ["0", "1", "0"],
             "impulse_Ns": "4", "start_s": "2", "duration_s": "0.1"},
            {"link": "l_ankle_2", "point_m": ["0", "0", "0"], "direction": ["1", "0", "0"],
             "force_N": "10", "start_s": "1", "duration_s": "0.05"}]
        extended["sensors"] = {"seed": "1", "ft_measure_direction": "child_to_parent",
                               "imu_heading_deg": "0",
                               "encoder_rad": {"noise_std": "0", "bias": "0",
                                               "quantum": "9.5874e-05"},
                               "imu_gyro_radps": {"noise_std": "0.001", "bias": "0",
                                                  "quantum": "0"}}
        extended["mismatch"] = {"realistic_placeholders": "false",
                                "all": {"mass_scale": "1", "inertia_scale": "1"},
                                "bodies": {"chest": {"mass_scale": "1.05",
                                                     "inertia_scale": "1.1"}}}
        extended["fall"] = {"min_base_height_m": "0.3", "max_tilt_deg": "45",
                            "touch_margin_m": "0.02"}
        floating = {"description": "a floating base", "duration_s": "1",
                    "initial": {"standing": "false", "base_position_m": ["0", "0", "0.7"],
                                "base_rpy_deg": ["0", "0", "0"]}}
        self.bases = shipped + [("extended", extended, False), ("floating", floating, False)]

    def relations(self, node, flat, duration=None):
        bad = []
        run = duration if duration is not None else flat.v("duration_s", 10.0)
        dt = flat.v("sim.period_s", 0.001) / flat.v("sim.substeps", 4)
        for i in range(len(node.get("pushes", []))):
            p = f"pushes[{i}]"
            d, s = flat.v(p + ".duration_s", 0.1), flat.v(p + ".start_s")
            if d < dt:
                bad.append(p + ".duration_s")
            if s + d > run:
                bad.append(p + ".start_s" if duration is None else "--duration")
        if flat.v("initial.settled") is True and flat.v("initial.drop_height_m", 0.0) > 0.0:
            bad.append("initial.settled")
        for k in ("base_position_m", "base_rpy_deg"):
            if f"initial.{k}" in flat and flat.v("initial.standing", True):
                bad.append(f"initial.{k}")
        return bad

    def checks(self, node, flat, paths, dump):
        if dump != "yaml":
            return []
        out = []
        for path in paths:
            d = dotted(path[:-1]) if isinstance(path[-1], int) else dotted(path)
            value = flat[d]
            m = re.fullmatch(r"pushes\[(\d+)\]\.(\w+)", d)
            if m:
                i, key = int(m[1]), m[2]
                at = ("pushes", i)
                if key == "direction":
                    n = math.sqrt(sum(x * x for x in value))
                    out += [yaml_check(at + ("direction", k), x / n, UNIT_TOL)
                            for k, x in enumerate(value)]
                elif key == "point_m":  # in the link's frame, a body's or a frame's
                    out += [yaml_check(at + ("point_m", k), float(x)) for k, x in enumerate(value)]
                elif key in ("impulse_Ns", "duration_s", "force_N"):
                    if key != "impulse_Ns":
                        out.append(yaml_check(at + (key,), float(value)))
                    impulse = flat.v(f"pushes[{i}].impulse_Ns")
                    if impulse is not None:
                        out.append(yaml_check(at + ("force_N",),
                                              impulse / flat.v(f"pushes[{i}].duration_s", 0.1)))
                else:
                    out.append(yaml_check(at + (key,), value if isinstance(value, str)
                                          else float(value)))
            elif d.startswith("initial.joints_deg."):
                out.append(yaml_check(tuple(d.split(".")), float(value), DEG_TOL))
            elif d in ("initial.base_position_m", "initial.base_rpy_deg"):
                tol = DEG_TOL if d.endswith("deg") else 0.0
                out += [yaml_check(("initial", d.split(".")[1], k), float(x), tol)
                        for k, x in enumerate(value)]
            elif d == "initial.drop_height_m":
                out.append(yaml_check(("initial", "drop_height_m"), float(value)))
                if value > 0:
                    out.append(yaml_check(("initial", "settled"), False))
            elif d.startswith(("initial.", "posture_hold.")) or d in ("duration_s", "description"):
                out.append(yaml_check(tuple(d.split(".")), value if isinstance(value, (bool, str))
                                      else float(value)))
            else:
                out += plant_checks(self.ctx.model, flat, d, value)
        return out


RATE_KEYS = ("feedback_hz", "status_hz", "rate_hz", "quaternion_hz", "gyro_hz", "accelerometer_hz")


def interface_problem(name):
    """firmware_if/topology.cpp's interface_name_problem: empty when the name is fine."""
    raw = name.encode()
    if not raw or len(raw) > 15 or name in (".", "..") or name.startswith("-"):
        return "bad"
    return "bad" if any(c in " \t\n\v\f\r/:" or ord(c) < 0x20 or ord(c) == 0x7F
                        for c in name) else ""


class Topology(FileType):
    name = "topology"

    def __init__(self, ctx):
        super().__init__(ctx)
        rate = Num(0, 1e6, lo_open=True)
        board = r"buses\[\d+\]\.boards\[\d+\]\."
        self.schema = [
            (r"control_rate_hz", Num(1, 1e4)),
            (r"detection\.(silent|stale)_after_periods", Num(1, 1000, integer=True)),
            (r"joint_defaults\.(feedback_hz|status_hz)", rate),
            (r"joint_defaults\.status_sporadic_max_hz", Num(0, 1e5)),
            (r"joint_defaults\.watchdog_s", Num(0, 10, lo_open=True)),
            (r"buses\[\d+\]\.name", Text()),
            (r"buses\[\d+\]\.interface", Text()),
            (r"buses\[\d+\]\.transport", Choice(("socketcan", "shared_memory"))),
            (r"buses\[\d+\]\.bitrate_bps", Num(1e4, 1e6, whole=True)),
            (r"buses\[\d+\]\.load_limit", Num(0, 1, lo_open=True)),
            (r"buses\[\d+\]\.polling_hz", Num(0, 1e4)),
            (board + "address", Num(1, 1000, integer=True)),
            (board + "(" + "|".join(RATE_KEYS) + ")", rate),
            (board + "status_sporadic_max_hz", Num(0, 1e5)),
            (board + "watchdog_s", Num(0, 10, lo_open=True)),
            (board + "force_full_scale_N", Num(0, 1e6, lo_open=True)),
            (board + "torque_full_scale_Nm", Num(0, 1e5, lo_open=True)),
            (board + "joint", Text(tuple(ctx.model.joints))),
            (board + "strain", Text(("l_foot_ft", "r_foot_ft"))),
            (board + "inertial", Text(("imu",))),
        ]
        base = load(open(ctx.path("firmware_if/topologies/icub_1khz.yaml")).read())
        extended = copy.deepcopy(base)
        extended["buses"][0].update({"load_limit": "0.8", "polling_hz": "20",
                                     "transport": "socketcan"})
        extended["buses"][0]["boards"][0].update({"feedback_hz": "1000", "status_hz": "10",
                                                  "status_sporadic_max_hz": "100",
                                                  "watchdog_s": "0.02"})
        self.bases = [("icub_1khz", base, True), ("extended", extended, False)]

    @staticmethod
    def boards(node):
        for i, bus in enumerate(node.get("buses", [])):
            for k, b in enumerate(bus.get("boards", [])):
                yield i, k, b, f"buses[{i}].boards[{k}]"

    def effective(self, node, flat):
        """Per board: kind, name and the rates it runs at (joint_defaults for the unset ones)."""
        defaults = {"feedback_hz": 1000.0, "status_hz": 10.0, "status_sporadic_max_hz": 100.0,
                    "watchdog_s": 0.02}
        for k in defaults:
            defaults[k] = flat.v(f"joint_defaults.{k}", defaults[k])
        out = []
        for i, k, b, p in self.boards(node):
            kind = "joint" if "joint" in b else "strain" if "strain" in b else "inertial"
            keys = {"joint": defaults, "strain": {"rate_hz": 1000.0},
                    "inertial": {"quaternion_hz": 1000.0, "gyro_hz": 1000.0,
                                 "accelerometer_hz": 1000.0}}[kind]
            values = {key: flat.v(f"{p}.{key}", dv) for key, dv in keys.items()}
            out.append((i, k, p, kind, b[kind], values))
        return out

    def relations(self, node, flat):
        bad = []
        control = flat.v("control_rate_hz", 1000.0)
        for key in ("feedback_hz", "status_hz"):
            if flat.v(f"joint_defaults.{key}", 0.0) > control:
                bad.append(f"joint_defaults.{key}")
        for i, k, p, kind, name, values in self.effective(node, flat):
            for key, hz in values.items():
                if key in RATE_KEYS and hz > control:
                    bad.append(f"{p}.{key}")
            address = flat.v(f"{p}.address")
            if address > (4 if kind == "joint" else 14):
                bad.append(f"{p}.address")
        names, interfaces = set(), set()
        for i, bus in enumerate(node.get("buses", [])):
            taken = set()
            for k, b in enumerate(bus.get("boards", [])):
                a = flat.v(f"buses[{i}].boards[{k}].address")
                if a in taken:
                    bad.append(f"buses[{i}].boards[{k}].address")
                taken.add(a)
            if flat.v(f"buses[{i}].transport", "socketcan") == "socketcan" and \
                    interface_problem(bus["interface"]):
                bad.append(f"buses[{i}].interface")
            if bus["name"] in names:
                bad.append(f"buses[{i}].name")
            if bus["interface"] in interfaces:
                bad.append(f"buses[{i}].interface")
            names.add(bus["name"])
            interfaces.add(bus["interface"])
        return bad

    def checks(self, node, flat, paths, dump):
        if dump == "interfaces":
            out = []
            for path in paths:
                m = re.fullmatch(r"buses\[(\d+)\]\.(interface|bitrate_bps)", dotted(path))
                if m and m[2] == "interface":
                    i = int(m[1])
                    out.append(Check(f"interfaces line {i + 1}",
                                     lambda lines, i=i: lines[i].rsplit(" ", 1)[0],
                                     node["buses"][i]["interface"]))
                elif m:
                    i = int(m[1])
                    out.append(Check(f"interfaces line {i + 1} bitrate",
                                     lambda lines, i=i: lines[i].rsplit(" ", 1)[1],
                                     int(flat[dotted(path)])))
            return out
        if dump != "busload":
            return []
        out, eff = [], self.effective(node, flat)
        control = flat.v("control_rate_hz", 1000.0)

        def stream(i, what):
            def getter(j):
                found = [s["frames_per_s"] for s in j["buses"][i]["streams"] if s["what"] == what]
                return found[0] if found else 0.0
            return getter

        def bound(fault):
            return lambda j: [b["bound_s"] for b in j["detection_bounds"] if b["fault"] == fault][0]

        streams = {"feedback_hz": ["feedback"], "status_hz": ["STATUS"],
                   "status_sporadic_max_hz": ["STATUS on change"], "rate_hz": ["force", "torque"],
                   "quaternion_hz": ["quaternion"], "gyro_hz": ["gyro"],
                   "accelerometer_hz": ["accelerometer"]}
        for path in paths:
            d = dotted(path)
            if d == "control_rate_hz":
                out.append(Check("control_rate_hz", lambda j: j["control_rate_hz"], float(control)))
            m = re.fullmatch(r"buses\[(\d+)\]\.(bitrate_bps|load_limit|polling_hz|name)", d)
            if m:
                i, key = int(m[1]), m[2]
                if key == "polling_hz":
                    out.append(Check(f"buses[{i}] polling requests", stream(i, "polling requests"),
                                     float(flat[d])))
                elif key == "name":
                    out.append(Check(f"buses[{i}].name", lambda j, i=i: j["buses"][i]["name"],
                                     flat[d]))
                else:
                    jkey = "limit" if key == "load_limit" else key
                    out.append(Check(f"buses[{i}].{jkey}", lambda j, i=i, k=jkey: j["buses"][i][k],
                                     float(flat[d])))
            m = re.fullmatch(r"(joint_defaults|buses\[\d+\]\.boards\[\d+\])\.(\w+)", d)
            if m and m[2] in streams:
                for i, k, p, kind, name, values in eff:
                    if m[1] != "joint_defaults" and p != m[1]:
                        continue
                    if m[1] == "joint_defaults" and f"{p}.{m[2]}" in flat:
                        continue
                    if m[2] in values:
                        for what in streams[m[2]]:
                            out.append(Check(f"{name} {what}", stream(i, f"{name} {what}"),
                                             float(values[m[2]])))
            if d.endswith("watchdog_s"):
                worst = max(v["watchdog_s"] for *_, kind, _, v in eff if kind == "joint")
                out.append(Check("lost setpoints bound", bound("lost setpoints (board watchdog)"),
                                 float(worst)))
            if d.startswith("detection."):
                n = flat[d]
                if "silent" in d:
                    interval = max(1.0 / v["feedback_hz"] for *_, kind, _, v in eff
                                   if kind == "joint")
                    fault = "silent joint board"
                else:
                    interval = max(1.0 / hz for *_, kind, _, v in eff if kind != "joint"
                                   for hz in v.values())
                    fault = "stale F/T or IMU"
                out.append(Check(fault + " bound", bound(fault), (n + 1) / control + interval,
                                 1e-9))
        return out


class Fault(FileType):
    name = "fault"
    stem_matters = True

    def __init__(self, ctx):
        super().__init__(ctx)
        p = r"(also\[\d+\]\.)?"
        kinds = ("frame_loss", "loss_burst", "late_frames", "duplicated_frames", "corrupt_payload",
                 "wrong_dlc", "silent_joint_board", "board_reset", "overcurrent", "encoder_jump",
                 "encoder_out_of_range", "ft_spike", "ft_loss", "imu_loss", "bus_off",
                 "babbling_node", "controller_overrun")
        self.schema = [
            (r"name", Text()),
            (r"description", Text()),
            (p + r"fault", Choice(kinds, alternatives=False)),
            (p + r"where\.bus", Text(("all", "torso", "left_arm", "right_arm", "left_hip",
                                      "left_knee_ankle", "right_hip", "right_knee_ankle",
                                      "feet_ft", "imu"))),
            (p + r"where\.direction", Choice(("to_host", "to_boards", "both"))),
            (p + r"where\.(id_mask|id_match)", Num(0, 0x7FF, integer=True)),
            (p + r"where\.joint", Text(tuple(ctx.model.joints))),
            (p + r"where\.sensor", Choice(("l_foot_ft", "r_foot_ft", "imu"), alternatives=False)),
            (p + r"where\.node", Text(None)),
            (p + r"when\.from", Choice(("run", "push", "trigger", "touchdown"))),
            (p + r"when\.start_s", Num(-3600, 3600)),
            (p + r"when\.duration_s", Num(0, 3600, lo_open=True)),
            (p + r"when\.duration_cycles", Num(1, 10000000, integer=True)),
            (p + r"parameters\.probability", Num(0, 1, lo_open=True)),
            (p + r"parameters\.seed", U64()),
            (p + r"parameters\.burst_cycles", Num(1, 1000000, integer=True)),
            (p + r"parameters\.burst_period_cycles", Num(2, 10000000, integer=True)),
            (p + r"parameters\.delay_cycles", Num(1, 100000, integer=True)),
            (p + r"parameters\.offset_rad", Num(-10, 10)),
            (p + r"parameters\.beyond_limit_rad", Num(0, 10, lo_open=True)),
            (p + r"parameters\.(force_N|torque_Nm)", Vec(3, Num(-1e4, 1e4))),
            (p + r"parameters\.frames", Num(1, 1000000, integer=True)),
            (p + r"parameters\.id", Num(0, 0x7FF, integer=True)),
            (p + r"parameters\.frames_per_cycle", Num(1, 1000, integer=True)),
            (p + r"parameters\.overrun_cycles", Num(1, 100000, integer=True)),
            (p + r"detection_bound_s", Num(0, 60, lo_open=True)),
            (r"expect\.reaction", Choice(("ride_through", "degrade", "safe_stop"))),
            (r"expect\.recovers", Bool()),
            (r"expect\.detection_bound_s", Num(0, 60, lo_open=True)),
            (r"expect\.outcome", Choice(("standing", "crane", "not_capturable"))),
            (r"expect\.judge_after_s", Num(0, 600, lo_open=True)),
        ]
        folder = ctx.path("hil/experiments/faults")
        by_kind, self.bases = {}, []
        for f in sorted(os.listdir(folder)):
            node = load(open(os.path.join(folder, f)).read())
            key = node["fault"] + ("+also" if "also" in node else "")
            if key not in by_kind:
                by_kind[key] = f
                self.bases.append((f[:-5], node, f == "bus_off.yaml"))

    def relations(self, node, flat):
        bad = []
        prefixes = [""] + [f"also[{i}]." for i in range(len(node.get("also", [])))]
        for p in prefixes:
            if flat.v(p + "when.from", "push") == "run" and flat.v(p + "when.start_s", 0.0) < 0:
                bad.append(p + "when.start_s")
            if p + "when.duration_s" in flat and p + "when.duration_cycles" in flat:
                bad.append(p + "when.duration_cycles")
            burst = flat.v(p + "parameters.burst_cycles")
            period = flat.v(p + "parameters.burst_period_cycles")
            if burst is not None and period is not None and period < burst + 1:
                bad.append(p + "parameters.burst_period_cycles")
            if flat.v(p + "parameters.offset_rad") == 0.0:
                bad.append(p + "parameters.offset_rad")
            if flat.v(p + "where.id_match", 0) & ~flat.v(p + "where.id_mask", 0):
                bad.append(p + "where.id_match")
            kind = flat.v(p + "fault")
            if kind == "ft_spike":
                spike = (flat.v(p + "parameters.force_N") or []) + \
                    (flat.v(p + "parameters.torque_Nm") or [])
                if not any(x != 0 for x in spike):
                    bad.append(p + "parameters")
        if flat.v("expect.judge_after_s", 5.0) < 1.0:
            bad.append("expect.judge_after_s")
        recovers = flat.v("expect.recovers")
        if recovers and (flat.v("expect.reaction") == "safe_stop" or
                         flat.v("expect.outcome") != "standing"):
            bad.append("expect.recovers")
        return bad

    def checks(self, node, flat, paths, dump):
        want = f"{node['name']} {node['fault']}"
        return [Check("the listed line", lambda lines: lines[0].rsplit(" ", 1)[0], want)]


def controller_relations(c):
    """The controller's rules relating fields (control/controller.cpp, control/estimator.cpp),
    on a map of dotted field -> value; the fields they name."""
    bad = []

    def need(ok, f):
        if not ok:
            bad.append("controller." + f)
    v = {k[len("controller."):]: x for k, x in c.items()}
    need(v["estimator.joint_velocity_cutoff_hz"] < 0.5 / v["estimator.period_s"],
         "estimator.joint_velocity_cutoff_hz")
    need(v["estimator.gyro_bias_window_s"] >= v["estimator.period_s"],
         "estimator.gyro_bias_window_s")
    need(v["estimator.contact_on_N"] > v["estimator.contact_off_N"], "estimator.contact_on_N")
    need(abs(v["period_s"] - v["estimator.period_s"]) < 1e-12, "estimator.period_s")
    r = {k: v[f"contact.cop_rectangle.{k}"] for k in ("x_min", "x_max", "y_min", "y_max")}
    need(r["x_min"] < v["sequence.com_target_x_m"] < r["x_max"], "sequence.com_target_x_m")
    need(r["y_min"] < v["sequence.com_target_y_m"] < r["y_max"], "sequence.com_target_y_m")
    margin = v["step.cop_margin_m"]
    need(2 * margin < r["x_max"] - r["x_min"] and 2 * margin < r["y_max"] - r["y_min"],
         "step.cop_margin_m")
    need(v["step.stance_toe_inset_m"] + 2 * margin < r["x_max"] - r["x_min"],
         "step.stance_toe_inset_m")
    need(v["step.touchdown_capture_s"] < v["step.recentre_duration_s"], "step.touchdown_capture_s")
    need(v["step.swing.freeze_before_landing_s"] < v["step.swing.step_time_s"],
         "step.swing.freeze_before_landing_s")
    need(v["knee_guard.full_flexion_rad"] < v["knee_guard.free_flexion_rad"],
         "knee_guard.full_flexion_rad")
    top = v["step.limits.max_step_length_m"]
    need(v["step.limits.min_step_length_m"] < top, "step.limits.min_step_length_m")
    need(v["step.limits.min_feet_distance_m"] < top, "step.limits.min_feet_distance_m")
    need(v["step.limits.min_lateral_offset_m"] <= top, "step.limits.min_lateral_offset_m")
    return bad


def robot_checks(d, value):
    if isinstance(value, list):
        return [yaml_check(tuple(d.split(".")) + (i,), float(x)) for i, x in enumerate(value)]
    return [yaml_check(tuple(d.split(".")), value if isinstance(value, (bool, int, str))
                       else float(value))]


class RobotConfig(FileType):
    name = "robot-config"

    def __init__(self, ctx):
        super().__init__(ctx)
        self.schema = [(re.escape(k), r) for k, r in ctx.robot_rules.items()]
        self.bases = [("robot", ctx.robot_base, True)]

    def relations(self, node, flat):
        bad = controller_relations({k: x for k, x in flat.items() if k.startswith("controller.")})
        crane = flat["startup.crane.enabled"]
        if crane:
            if not flat["startup.crane.homing_timeout_s"] > flat["startup.crane.homing_settle_s"]:
                bad.append("startup.crane.homing_timeout_s")
            if not flat["startup.crane.ground_timeout_s"] > flat["startup.crane.ground_settle_s"]:
                bad.append("startup.crane.ground_timeout_s")
            limits = self.ctx.model.limits
            if not all(limits[j][0] <= q <= limits[j][1]
                       for j, q in zip(self.ctx.model.joints, flat["startup.crane.home_rad"])):
                bad.append("startup.crane.home_rad")
        if not (crane or flat["startup.interface.joint_mode"] == "torque"):
            bad.append("startup.interface.joint_mode")
        if not float(flat["runner.overrun.hard_deadline_ns"]) < flat["controller.period_s"] * 1e9:
            bad.append("runner.overrun.hard_deadline_ns")
        return bad

    def checks(self, node, flat, paths, dump):
        out = []
        for path in paths:
            d = dotted(path[:-1]) if isinstance(path[-1], int) else dotted(path)
            out += robot_checks(d, flat[d])
        return out


# ------------------------------------------------------------------------------------------------
# Cases.


@dataclass
class Case:
    group: str                  # the summary's row
    name: str                   # unique
    argv: list                  # {F}: the case's file, {D}: its folder
    expect: object              # Error | Accept
    content: object = None      # bytes, or a special: ("dir",), ("fifo",), ("path", P), ("none",)
    stem: str = "input"         # the file's name without .yaml
    needs: str = ""             # a feature the program must offer (else pending)
    files: dict = field(default_factory=dict)  # more files in the folder: name -> bytes
    links: dict = field(default_factory=dict)  # symbolic links in the folder: name -> target


@dataclass
class Consumer:
    """A command that reads a file type: how its acceptance shows."""
    label: str
    argv: list
    accept: str                 # yaml | busload | interfaces | faultlist | exit0 | rc01 | sentinel
    sentinel: str = ""          # accept == sentinel: what the later refusal says ({D} allowed)
    needs: str = ""
    fields: bool = False        # also runs the field mutations
    error_only: bool = False    # an accepted file would run: only the expected errors


class Context:
    def __init__(self, args):
        self.source = os.path.abspath(args.source)
        self.sil, self.controller = os.path.abspath(args.sil), os.path.abspath(args.controller)
        self.model = read_model(args.source)
        robot_text = open(self.path("hil/runtime/robot.yaml")).read()
        self.robot_rules = robot_rules(robot_text)
        self.robot_base = load(robot_text)
        self.features = set()

    def path(self, rel):
        return os.path.join(self.source, rel)


def consumers(ctx, ft):
    sil, ctl = ctx.sil, ctx.controller
    missing = "{D}/missing/out"
    fault_file = ctx.path("hil/experiments/faults/bus_off.yaml")
    topo = "{D}/vcan_topology.yaml"
    if ft.name == "experiment":
        return [
            Consumer("push-recovery", [sil, "push-recovery", "{F}", "--print-config"], "yaml",
                     needs="push-print-config", fields=True),
            Consumer("faults", [sil, "faults", "--experiment", "{F}", fault_file, "--list"],
                     "exit0", fields=True),
            Consumer("timing", [sil, "timing", "{F}", "--json", missing + ".json"], "sentinel",
                     sentinel=missing + ".json"),
            Consumer("sil", [sil, "sil", "{F}", "--topology", missing + ".yaml"], "sentinel",
                     sentinel=missing + ".yaml"),
            Consumer("sil-plant", [sil, "sil-plant", "{F}", "--topology", missing + ".yaml"],
                     "sentinel", sentinel=missing + ".yaml"),
            Consumer("sil-controller", [sil, "sil-controller", "{F}", "--mode", "lockstep",
                                        "--topology", missing + ".yaml"], "sentinel",
                     sentinel=missing + ".yaml"),
            Consumer("push-sweep", [sil, "push-sweep", "{F}", "--quiet"], "exit0",
                     error_only=True),
        ]
    if ft.name == "scenario":
        return [
            Consumer("sim", [sil, "sim", "{F}", "--print-config"], "yaml",
                     needs="sim-print-config", fields=True),
            Consumer("sim-csv", [sil, "sim", "{F}", "--csv", missing + ".csv"], "sentinel",
                     sentinel=missing + ".csv", fields=True),
        ]
    if ft.name == "topology":
        return [
            Consumer("bus-load", [ctl, "bus-load", "{F}", "--json", "{D}/load.json"], "busload",
                     fields=True),
            Consumer("interfaces", [ctl, "interfaces", "{F}"], "interfaces", fields=True),
            Consumer("preflight", [ctl, "preflight", "{F}", "--no-host", "--no-privileges",
                                   "--root", "{D}"], "rc01"),
            # error_only: an accepted topology on the robot's interfaces could run.
            Consumer("run", [ctl, "run", "--topology", "{F}"], "exit0", error_only=True),
            Consumer("sil", [sil, "sil", "--topology", "{F}"], "exit0", error_only=True),
            Consumer("sil-plant", [sil, "sil-plant", "--topology", "{F}"], "exit0",
                     error_only=True),
        ]
    if ft.name == "fault":
        return [Consumer("faults", [sil, "faults", "{F}", "--list"], "faultlist", fields=True)]
    return [
        Consumer("print-config", [ctl, "print-config", "--config", "{F}"], "yaml", fields=True),
        Consumer("run", [ctl, "run", "--config", "{F}", "--topology", topo], "sentinel",
                 sentinel="pre-flight error"),
    ]


def vcan_topology(ctx):
    """The default topology on interfaces no host has (vcan names: a stretched clock is allowed):
    icub-controller run stops at its pre-flight."""
    node = load(open(ctx.path("firmware_if/topologies/icub_1khz.yaml")).read())
    for i, bus in enumerate(node["buses"]):
        bus["interface"] = f"vcanx{i}"
    return emit(node).encode()


def field_mutations(ft, node, path, rule, value):
    """(name, mutated node, mutated path, element rule) of one field."""
    out = []
    if isinstance(rule, Vec):
        ones = lambda n: "[" + ", ".join(["1"] * n) + "]"
        for name, text in (("word", "abc"), ("short", ones(rule.size - 1)),
                           ("long", ones(rule.size + 1)),
                           ("map", "{a: 1}")):
            out.append((name, replaced(node, path, Raw(text)), path, None))
        if rule.nonzero:
            out.append(("zero", replaced(node, path, ["0"] * rule.size), path, None))
        for name, text in number_mutations(rule.elem):
            out.append((f"[0]={name}", replaced(node, path + (0,), Raw(text)), path + (0,),
                        rule.elem))
        return out
    if isinstance(rule, (Num, U64, OneOf)):
        muts = number_mutations(rule)
    else:
        muts = other_mutations(rule, value)
    return [(name, replaced(node, path, Raw(text)), path, rule) for name, text in muts]


def expected_for(ft, node, path, rule, mutated_value, dump):
    """Error or Accept for the node with path set: the field's rule, then the relations."""
    if rule is None:  # the whole vector replaced by a non-vector
        return Error(["{F}"], [dotted(path)])
    value = parse_any(rule, mutated_value)
    if value is REFUSED:
        return Error(["{F}"], [dotted(path)])
    flat = ft.flat(node)
    bad = ft.relations(node, flat)
    if bad:
        return Error(["{F}"], bad)
    return Accept(dump, ft.checks(node, flat, [path], dump))


def file_cases(ctx, ft):
    cases = []
    cons = consumers(ctx, ft)
    seen_fields = {}
    for label, node, shipped in ft.bases:
        text = emit(node).encode()
        stem = label if ft.stem_matters else "input"
        # The base itself: accepted, every field as written.
        flat = ft.flat(node)
        paths = [p for p, _ in leaves(node) if ft.rule(dotted(p)) is not None]
        for c in cons:
            if c.error_only or not (shipped or c.fields):
                continue
            cases.append(Case(ft.name, f"{ft.name}/{label}/base/{c.label}", c.argv,
                              Accept(c.accept, ft.checks(node, flat, paths, c.accept), c.sentinel),
                              text, stem, c.needs))
        # Every field.
        for path, value in leaves(node):
            rule = ft.rule(dotted(path))
            generic = ft.generic(dotted(path))
            if rule is None:
                continue
            muts = field_mutations(ft, node, path, rule, value)
            seen = seen_fields.get(generic, 0)
            seen_fields[generic] = seen + 1
            if seen > 1:
                continue
            if seen == 1 or re.fullmatch(ft.covered, generic):
                # a repeated structure's field, another base's, another reader's: a spot check
                muts = [m for m in muts if m[0] in ("nan", "[0]=nan", "bogus")][:1]
            for name, mutated, mpath, mrule in muts:
                for c in cons:
                    if not c.fields:
                        continue
                    if c.accept != "yaml" and c.needs == "" and any(
                            x.needs and x.needs in ctx.features and x.fields for x in cons):
                        continue  # the dump covers the field mutations
                    exp = expected_for(ft, mutated, mpath, mrule, get(mutated, mpath), c.accept)
                    if isinstance(exp, Accept):
                        exp.sentinel = c.sentinel
                        if c.accept in ("interfaces",) and not exp.checks:
                            continue  # nothing of it in that dump
                    elif c.accept == "interfaces" and not dotted(mpath).endswith(
                            ("interface", "bitrate_bps")):
                        continue
                    cases.append(Case(ft.name,
                                      f"{ft.name}/{label}/{dotted(mpath)}={name}/{c.label}",
                                      c.argv, exp, emit(mutated).encode(), stem, c.needs))
        if not shipped:
            continue
        for name, content, exp in whole_file_mutations(ft, node, text):
            for c in cons:
                if c.error_only and isinstance(exp, Accept):
                    continue
                e = copy.deepcopy(exp)
                if isinstance(e, Accept):
                    e = Accept(c.accept, ft.checks(node, flat, paths, c.accept), c.sentinel)
                cases.append(Case(ft.name, f"{ft.name}/{label}/file:{name}/{c.label}", c.argv, e,
                                  content, stem, c.needs))
        for name, mutated, exp in shape_mutations(ft, node):
            for c in cons:
                if not c.fields or (c.accept == "interfaces" and "interface" not in name):
                    continue
                if isinstance(exp, Accept):
                    exp = Accept(c.accept, ft.checks(mutated, ft.flat(mutated), [
                        p for p, _ in leaves(mutated) if ft.rule(dotted(p)) is not None],
                        c.accept), c.sentinel)
                cases.append(Case(ft.name, f"{ft.name}/{label}/shape:{name}/{c.label}", c.argv,
                                  exp, emit(mutated).encode(), stem, c.needs))
    topo = vcan_topology(ctx)
    for c in cases:
        c.files["vcan_topology.yaml"] = topo
    return cases


def whole_file_mutations(ft, node, text):
    """The file as a whole: (name, content, expectation); an Accept's checks are filled in per
    consumer."""
    half = len(text) // 2
    while text[half - 1:half] == b"\n":  # cut inside a line: a line boundary is a shorter file
        half += 1
    numeric = [p for p, v in leaves(node) if isinstance(v, str) and DECIMAL.match(v)
               and isinstance(ft.rule(dotted(p)), Num)]
    first_line_end = text.index(b"\n") + 1
    pad = lambda n: b"#" + b"x" * (n - 2) + b"\n"
    err = Error(["{F}"])
    out = [
        ("empty", b"", err),
        ("comment-only", b"# only a comment\n", err),
        ("blank-lines", b"\n\n\n", err),
        ("truncated-half", text[:half], err),
        ("no-final-newline", text[:-1], err),
        ("directory", ("dir",), err),
        ("fifo", ("fifo",), err),
        ("dev-null", ("path", os.devnull), Error([os.devnull])),
        ("dev-zero", ("path", "/dev/zero"), Error(["/dev/zero"])),
        ("missing", ("none",), err),
        ("over-1MiB", text + pad(MIB + 1 - len(text)), err),
        ("exactly-1MiB", text + pad(MIB - len(text)), Accept("")),
        ("nul-byte", text[:first_line_end] + b"# a NUL \x00 in a comment\n" + text[first_line_end:],
         err),
        ("second-document", text + b"---\n" + text, err),
        ("explicit-document-start", b"---\n" + text, Accept("")),
        ("crlf-line-ends", text.replace(b"\n", b"\r\n"), Accept("")),
        ("top-level-list", b"- a\n- b\n", err),
        ("top-level-scalar", b"hello\n", err),
        ("complex-key", b"? [a, b]\n: 1\n" + text, err),
        ("syntax-error", text + b"key: [unclosed\n", err),
    ]
    if len(numeric) >= 2:
        a, b = numeric[0], numeric[1]
        aliased = replaced(replaced(node, a, Raw("&anchor " + get(node, a))), b, Raw("*anchor"))
        out.append(("anchor-alias", emit(aliased).encode(), err))
        out.append(("anchor-only", emit(replaced(node, a, Raw("&anchor " + get(node, a)))).encode(),
                    err))
    return out


def shape_mutations(ft, node):
    """Keys and sections: (name, node or bytes, expectation)."""
    out = []
    first = next(iter(node))
    dup = Pairs(list(node.items()) + [(first, node[first])])
    out.append(("duplicate-top-key", dup, Error(["{F}"], [first])))
    out.append(("unknown-top-key", dict(node, bogus_key="1"), Error(["{F}"], ["bogus_key"])))
    section = next((k for k, v in node.items() if is_map(v)), None)
    if section is not None:
        inner = node[section]
        key = next(iter(inner))
        dup = copy.deepcopy(node)
        dup[section] = Pairs(list(inner.items()) + [(key, inner[key])])
        out.append(("duplicate-nested-key", dup, Error(["{F}"], [f"{section}.{key}"])))
        out.append(("unknown-nested-key", replaced(node, (section, "bogus_key"), "1"),
                    Error(["{F}"], [f"{section}.bogus_key"])))
        out.append(("section-scalar", replaced(node, (section,), "5"), Error(["{F}"], [section])))
        out.append(("section-list", replaced(node, (section,), ["1", "2"]),
                    Error(["{F}"], [section])))
    scenario_only = {"experiment": ["pushes", "duration_s", "initial", "posture_hold"]}
    for key in scenario_only.get(ft.name, []):
        extra = {"pushes": [{"link": "chest", "direction": ["0", "1", "0"], "force_N": "1",
                             "start_s": "1", "duration_s": "0.1"}],
                 "duration_s": "5", "initial": {"standing": "true"},
                 "posture_hold": {"kp_Nmprad": "100"}}[key]
        out.append((f"scenario-section-{key}", dict(node, **{key: extra}), Error(["{F}"], [key])))
    if ft.name == "experiment" and "push" in node["experiment"]:
        both = replaced(node, ("experiment", "push", "impulse_Ns"), "4")
        out.append(("push-j0-and-impulse", both, Error(["{F}"], ["experiment.push"])))
    if ft.name == "experiment":
        # A pushes list: one timing per push, 1 to 16 of them, never beside push:.
        at = lambda t: {"at_s": t, "impulse_Ns": "1"}
        p0 = "experiment.pushes[0]"
        both_lists = replaced(with_pushes(node, [at("1")]), ("experiment", "push"),
                              {"after_one_foot_s": "1"})
        for name, mutated, exp in [
                ("push-and-pushes", both_lists, Error(["{F}"], ["experiment.pushes"])),
                ("pushes-empty", with_pushes(node, []), Error(["{F}"], ["experiment.pushes"])),
                ("pushes-17", with_pushes(node, [at(str(i)) for i in range(17)]),
                 Error(["{F}"], ["experiment.pushes"])),
                ("pushes-16", with_pushes(node, [at(str(i)) for i in range(16)]), Accept("")),
                ("pushes-a-map", with_pushes(node, {"at_s": "1"}),
                 Error(["{F}"], ["experiment.pushes"])),
                ("pushes-two-timings", with_pushes(node, [dict(at("1"), after_touchdown_s="1")]),
                 Error(["{F}"], [p0 + ".after_touchdown_s"])),
                ("pushes-no-timing", with_pushes(node, [{"impulse_Ns": "1"}]),
                 Error(["{F}"], [p0])),
                ("pushes-unknown-key", with_pushes(node, [dict(at("1"), force_N="1")]),
                 Error(["{F}"], [p0 + ".force_N"])),
                ("pushes-negative-delay", with_pushes(node, [{"after_touchdown_s": "-1"}]),
                 Error(["{F}"], [p0 + ".after_touchdown_s"])),
                ("pushes-touchdown-0",
                 with_pushes(node, [{"after_touchdown_s": "1", "touchdown": "0"}]),
                 Error(["{F}"], [p0 + ".touchdown"])),
                ("pushes-trigger-with-touchdown-timing",
                 with_pushes(node, [{"after_touchdown_s": "1", "trigger": "2"}]),
                 Error(["{F}"], [p0 + ".trigger"])),
                ("pushes-j0-and-impulse", with_pushes(node, [dict(at("1"), j0_fraction="1")]),
                 Error(["{F}"], [p0]))]:
            out.append((name, mutated, exp))
        for own, mirrored in Experiment.MIRRORS:
            value = {"experiment.stepping": "true", "experiment.placement_model": "flip",
                     "experiment.step_time_s": "0.55"}.get(own, "1" if "gain" in own else "0")
            m = replaced(node, tuple(own.split(".")), value)
            m = replaced(m, tuple(mirrored.split(".")), value)
            out.append((f"both-{own}-and-{mirrored}", m, Error(["{F}"], [mirrored])))
        out.append(("sim-period-not-the-controllers", replaced(node, ("sim", "period_s"), "0.002"),
                    Error(["{F}"], ["sim.period_s"])))
        out.append(("controller-period-not-the-rate",
                    replaced(node, ("controller", "period_s"), "0.002"),
                    Error(["{F}"], ["controller.period_s"])))
    if ft.name == "scenario":
        # A push on a frame of interest: its point is in the frame, and so in the dump.
        frame_push = {"link": "imu_frame", "point_m": ["0.01", "0.02", "0.03"],
                      "direction": ["0", "1", "0"], "force_N": "10", "start_s": "1",
                      "duration_s": "0.05"}
        out.append(("push-on-a-frame", replaced(node, ("pushes",), [frame_push]), Accept("")))
    if ft.name == "fault":
        out.append(("name-not-the-stem", replaced(node, ("name",), "another_name"),
                    Error(["{F}"], ["name"])))
        out.append(("name-empty", replaced(node, ("name",), ""), Error(["{F}"], ["name"])))
        out.append(("fault-unknown", replaced(node, ("fault",), "bogus_fault"),
                    Error(["{F}"], ["fault"])))
        out.append(("expect-missing", {k: v for k, v in node.items() if k != "expect"},
                    Error(["{F}"], ["expect"])))
    if ft.name == "topology":
        for name, iface, ok in [("empty", "", False), ("16-chars", "a" * 16, False),
                                ("15-chars", "a" * 15, True), ("space", "can 0", False),
                                ("slash", "can/0", False), ("colon", "can:0", False),
                                ("dot", ".", False), ("dotdot", "..", False),
                                ("leading-dash", "-can0", False), ("tab", "can\t0", False),
                                ("control", "can\x01", False), ("duplicate", "can1", False),
                                ("16-bytes-8-chars", "\u00fc" * 8, False),
                                ("non-ascii-ok", "can\u00fc", True)]:
            m = replaced(node, ("buses", 0, "interface"), iface)
            exp = Error(["{F}"], ["buses[0].interface", "buses[1].interface"])
            if ok:
                exp = Accept("", [])
            out.append((f"interface-{name}", m, exp))
        out.append(("bus-name-twice", replaced(node, ("buses", 1, "name"), "torso"),
                    Error(["{F}"], ["buses[1].name"])))
        out.append(("joint-twice",
                    replaced(node, ("buses", 1, "boards", 0, "joint"), "torso_pitch"),
                    Error(["{F}"], ["buses[1].boards[0].joint"])))
        out.append(("joint-missing", replaced(node, ("buses", 0, "boards"),
                                              node["buses"][0]["boards"][:2]),
                    Error(["{F}"], ["buses"])))
        out.append(("no-buses", replaced(node, ("buses",), []), Error(["{F}"], ["buses"])))
    return out


# ------------------------------------------------------------------------------------------------
# Command-line options.


@dataclass
class Opt:
    name: str
    rule: object = None        # None: a flag
    checks: Callable = None    # value -> [Check] on the dump
    extra: tuple = ()          # what the option needs besides itself
    refuse: Callable = None    # value -> the names an accepted value is still refused with
    nargs: int = 1
    spot: bool = False         # defined by the code of an option tested in full: a few values


@dataclass
class Cmd:
    prog: str
    sub: str
    opts: list
    args: tuple = ()           # always given (inputs)
    dump: str = ""             # yaml | busload: accepted values are checked in it
    dump_args: tuple = ()
    needs: str = ""
    sentinel: tuple = ()       # args with which an accepted run stops at a known refusal
    sentinel_text: str = ""
    outputs: tuple = ()
    inputs: tuple = ()         # (name, args)


def cli_parse(rule, text):
    """cli_checks.hpp's number_in, integer_in and seed; CLI::IsMember."""
    if isinstance(rule, Num):
        if rule.integer:
            if not re.fullmatch(r"-?\d{1,19}", text) or not -(2**63) <= int(text) < 2**63:
                return REFUSED
            x = int(text)
        else:
            try:
                x = float(text)
            except ValueError:
                return REFUSED
            if "_" in text:
                return REFUSED
        return x if rule.contains(x) else REFUSED
    if isinstance(rule, U64):
        return int(text) if re.fullmatch(r"\d{1,20}", text) and int(text) < 2**64 else REFUSED
    if isinstance(rule, OneOf):
        return int(text) if re.fullmatch(r"-?\d+", text) and int(text) in rule.values else REFUSED
    if isinstance(rule, Choice):
        return text if text in rule.options else REFUSED
    return text


def cli_values(rule):
    if isinstance(rule, Choice):
        return [(o, o) for o in rule.options] + [("bogus", "bogus"), ("empty", "")]
    if isinstance(rule, OneOf):
        return [(str(v), str(v)) for v in rule.values] + [
            ("other", "500"), ("0", "0"), ("-1", "-1"), ("word", "abc"), ("nan", "nan"),
            ("empty", "")]
    if isinstance(rule, U64):
        return [("0", "0"), ("-1", "-1"), ("2^64-1", str(2**64 - 1)), ("2^64", str(2**64)),
                ("word", "abc"), ("fraction", "1.5"), ("nan", "nan"), ("plus", "+1"),
                ("empty", "")]
    if isinstance(rule, Text):
        return []
    out = [("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"), ("-1", "-1"), ("0", "0"),
           ("huge", "1e300"), ("tiny", "1e-300"), ("word", "abc"), ("empty", "")]
    if rule.integer:
        out += [("fraction", "1.5"), ("2^63", str(2**63)), ("hex", "0x10")]
        for end, step in ((rule.lo, -1), (rule.hi, 1)):
            out += [(f"end-{int(end)}", str(int(end))), (f"past-{int(end)}", str(int(end) + step))]
    else:
        for end, toward in ((rule.lo, -INF), (rule.hi, INF)):
            if math.isfinite(end) and end != 0.0:
                out += [(f"end-{fmt(float(end))}", fmt(float(end))),
                        (f"past-{fmt(float(end))}", fmt(math.nextafter(end, toward))),
                        (f"inside-{fmt(float(end))}", fmt(math.nextafter(end, -toward)))]
    seen, unique = set(), []
    for n, t in out:
        if t not in seen:
            seen.add(t)
            unique.append((n, t))
    return unique


def y(*path):
    """A check of one dumped field: value -> [Check]."""
    return lambda v: [yaml_check(path, v if isinstance(v, (int, str)) else float(v))]


def commands(ctx):
    num, integer = Num, lambda lo, hi: Num(lo, hi, integer=True)
    sec = lambda hi: Num(0, hi, lo_open=True)
    missing = "{D}/missing/out"
    csv_sentinel, json_sentinel = ("--csv", missing + ".csv"), ("--json", missing + ".json")
    topo_sentinel = ("--topology", missing + ".yaml")

    def j0(v):
        if v > 0:
            return [yaml_check(("experiment", "push", "j0_fraction"), float(v))]
        return [Check("experiment.push impulse", lambda d: d["experiment"]["push"].get(
            "j0_fraction", d["experiment"]["push"].get("impulse_Ns")), 0.0)]

    def spread(v):
        def within(d):
            scales = [float(b["mass_scale"]) for b in d["mismatch"]["bodies"].values()]
            return all((s == 1.0) if v == 0 else (1 - v <= s <= 1 + v) for s in scales)
        return [Check("mismatch.bodies.*.mass_scale", lambda d: d, within)]

    both = lambda *p: lambda v: sum((y(*q)(v) for q in p), [])
    deadline = lambda v: ["--deadline-ms"] if round(v * 1e6) >= 1e6 else []  # < the period
    nonzero = lambda v: ["--push-direction"] if not math.hypot(v, v) > 1e-9 else []
    push = [
        Opt("--model", Choice(("flip", "lip")), both(("experiment", "placement_model"),
                                                     ("controller", "step", "model"))),
        Opt("--no-step", None, lambda v: [yaml_check(("experiment", "stepping"), not v),
                                          yaml_check(("controller", "step", "enabled"), not v)]),
        Opt("--push-j0", num(0, 100), j0),
        Opt("--push-impulse", num(0, 1000), lambda v: [
            yaml_check(("experiment", "push", "impulse_Ns"), float(v))] if v > 0 else j0(0)),
        Opt("--step-time", num(0.2, 2), both(("experiment", "step_time_s"),
                                             ("controller", "step", "swing", "step_time_s"))),
        Opt("--seed", integer(0, 2**63 - 1), y("sensors", "seed")),
        Opt("--rate", OneOf((100, 1000)), lambda v: y("experiment", "rate_hz")(v) + y(
            "controller", "period_s")(1.0 / v) + Experiment.sim_checks(
                Flat({"experiment.rate_hz": v}))),
        Opt("--mass-spread", num(0, 0.49), spread),
        Opt("--mass-seed", U64()),
        Opt("--transport", Choice(("can", "direct"))),
        Opt("--startup", Choice(("standing", "crane"))),
        Opt("--quiet"),
    ]
    balance = [
        Opt("--duration", sec(3600)), Opt("--one-foot-at", num(-3600, 3600)),
        Opt("--push-impulse", num(0, 1000)), Opt("--push-j0", num(0, 100)),
        Opt("--push-at", num(0, 3600)),
        Opt("--push-direction", num(-1000, 1000), nargs=2, refuse=nonzero),
        Opt("--seed", U64()), Opt("--rate", OneOf((100, 1000))),
        Opt("--every", integer(1, 1000000)), Opt("--precision", integer(1, 17)), Opt("--quiet"),
    ]
    # sil, sil-plant and sil-controller take these from one function (add_sil_options): in full
    # on sil, spot checks on the other two.
    spot = lambda opts: [Opt(o.name, o.rule, o.checks, o.extra, o.refuse, o.nargs, True)
                         for o in opts]
    sil_common = [
        Opt("--mode", Choice(("paced", "vcan", "lockstep"))), Opt("--keep-interfaces"),
        Opt("--session", Text()),
        Opt("--read-at", num(0, 1000)), Opt("--time-scale", num(1, 1000)),
        Opt("--strict-latency"), Opt("--start-delay", sec(60)), Opt("--max-duration", sec(3600)),
        Opt("--quiet"),
    ]
    run = [
        Opt("--priority", integer(1, 99)), Opt("--cpu", integer(0, 4095)),
        Opt("--require-realtime"), Opt("--lenient"), Opt("--max-overruns", integer(0, 1000000)),
        Opt("--deadline-ms", num(0, 1000), refuse=deadline), Opt("--duration", sec(1e7)),
        Opt("--supported"), Opt("--sync-offset-ms", num(0, 1000), extra=("--supervisor", "x")),
        Opt("--time-scale", num(1, 1000)), Opt("--startup", Choice(("crane", "standing"))),
        Opt("--gain-ramp", num(0, 30)), Opt("--csv-every", integer(1, 1000000)), Opt("--quiet"),
        Opt("--allow-root"), Opt("--skip-preflight"), Opt("--supervisor", Text()),
    ]
    sil, ctl = "sil", "controller"
    return [
        Cmd(sil, "push-recovery", push, dump="yaml", dump_args=("--print-config",),
            needs="push-print-config", sentinel=csv_sentinel, sentinel_text=missing + ".csv",
            outputs=("--csv", "--candump", "--plot"), inputs=(("experiment", ("{EXP}",)),)),
        Cmd(sil, "push-sweep", [
            Opt("--stance", Choice(("left", "right", "two-feet", "all"))),
            Opt("--directions", Choice(("lateral", "forward", "backward", "diagonal", "inward",
                                        "backward-lateral", "forward-inward", "backward-inward",
                                        "all"))),
            Opt("--step-times", num(0.2, 2)), Opt("--resolution", sec(100)),
            Opt("--jobs", integer(1, 1024)), Opt("--quiet")],
            sentinel=csv_sentinel, sentinel_text=missing + ".csv", outputs=("--csv", "--plot"),
            inputs=(("experiment", ("{EXP}",)),)),
        Cmd(sil, "balance", balance, sentinel=csv_sentinel, sentinel_text=missing + ".csv",
            outputs=("--csv", "--plot")),
        Cmd(sil, "sim", [Opt("--duration", sec(3600), y("duration_s")),
                         Opt("--every", integer(1, 1000000)), Opt("--precision", integer(1, 17)),
                         Opt("--quiet")],
            args=("{SCN}",), dump="yaml", dump_args=("--print-config",), needs="sim-print-config",
            sentinel=csv_sentinel, sentinel_text=missing + ".csv", outputs=("--csv",),
            inputs=(("scenario", ("{SCN}",)),)),
        Cmd(sil, "model-summary", []),
        Cmd(sil, "faults", [Opt("--experiment", Text()), Opt("--quiet"), Opt("--list")],
            sentinel=json_sentinel,
            sentinel_text=missing + ".json", outputs=("--json",),
            inputs=(("scenarios", ("{FLT}",)), ("--experiment", ("--experiment", "{EXP}")))),
        Cmd(sil, "timing", [Opt("--repeat", integer(1, 100000)), Opt("--realtime"),
                            Opt("--no-clock"), Opt("--quiet")],
            sentinel=json_sentinel, sentinel_text=missing + ".json", outputs=("--json",),
            inputs=(("experiment", ("{EXP}",)),)),
        Cmd(sil, "sil", sil_common + [Opt("--timeout", sec(1e6))], sentinel=topo_sentinel,
            sentinel_text=missing + ".yaml", outputs=("--csv", "--candump", "--plant-csv"),
            inputs=(("experiment", ("{EXP}",)), ("--topology", ("--topology", "{TOP}")))),
        Cmd(sil, "sil-plant", spot(sil_common) + [Opt("--lockstep-fd", integer(0, 1048576))],
            sentinel=topo_sentinel, sentinel_text=missing + ".yaml", outputs=("--csv", "--candump"),
            inputs=(("experiment", ("{EXP}",)), ("--topology", ("--topology", "{TOP}")))),
        Cmd(sil, "sil-controller", spot(sil_common) + [Opt("--lockstep-fd", integer(0, 1048576))],
            sentinel=topo_sentinel, sentinel_text=missing + ".yaml", outputs=("--csv", "--candump"),
            inputs=(("experiment", ("{EXP}",)), ("--topology", ("--topology", "{TOP}")))),
        Cmd(ctl, "run", run, sentinel=("--topology", "{D}/vcan_topology.yaml"),
            sentinel_text="pre-flight error", outputs=("--csv", "--candump"),
            inputs=(("--config", ("--config", "{CFG}")), ("--topology", ("--topology", "{TOP}")))),
        Cmd(ctl, "preflight", [Opt("--root", Text()), Opt("--min-txqueuelen", integer(1, 1000000)),
                               Opt("--cpu", integer(0, 4095)), Opt("--allow-root"),
                               Opt("--no-privileges"), Opt("--no-host")],
            sentinel=(missing + ".yaml",), sentinel_text=missing + ".yaml"),
        Cmd(ctl, "interfaces", []),
        Cmd(ctl, "bus-load", [Opt("--limit", num(0.01, 1), lambda v: [
            Check(f"buses[{i}].limit", lambda j, i=i: j["buses"][i]["limit"], float(v))
            for i in range(9)]), Opt("--detail")],
            dump="busload", dump_args=("--json", "{D}/load.json"), outputs=("--json",),
            inputs=(("topology", ("{TOP}",)),)),
        Cmd(ctl, "print-config", [Opt("--config", Text())]),
    ]


def cli_cases(ctx):
    cases = []
    inputs = {
        "{EXP}": ("experiment.yaml", "hil/experiments/scenarios/paper_push_recovery.yaml"),
        "{SCN}": ("scenario.yaml", "sim/scenarios/standing.yaml"),
        "{FLT}": ("bus_off.yaml", "hil/experiments/faults/bus_off.yaml"),
        "{TOP}": ("topology.yaml", "firmware_if/topologies/icub_1khz.yaml"),
        "{CFG}": ("robot.yaml", "hil/runtime/robot.yaml"),
    }
    files = {name: open(ctx.path(rel), "rb").read() for name, rel in inputs.values()}
    files["vcan_topology.yaml"] = vcan_topology(ctx)

    def fix(args):
        out = []
        for a in args:
            for k, (name, _) in inputs.items():
                a = a.replace(k, "{D}/" + name)
            out.append(a)
        return out

    for cmd in commands(ctx):
        exe = ctx.sil if cmd.prog == "sil" else ctx.controller
        group = f"cli icub-{cmd.prog} {cmd.sub}"
        base = [exe, cmd.sub] + fix(cmd.args)
        dumped = cmd.dump and (not cmd.needs or cmd.needs in ctx.features)
        tail = list(cmd.dump_args) if dumped else list(cmd.sentinel)
        tail = fix(tail)

        def add(name, argv, exp, needs=""):
            cases.append(Case(group, f"{group}/{name}", argv, exp, ("none",), files=dict(files),
                              needs=needs))

        def accepted(checks):
            if dumped:
                return Accept(cmd.dump if cmd.dump != "yaml" else "yaml",
                              checks if cmd.dump == "yaml" or cmd.dump == "busload" else [])
            if cmd.sentinel:
                return Accept("sentinel", [], cmd.sentinel_text)
            return Accept("exit0")

        for opt in cmd.opts:
            if opt.rule is None:
                if opt.checks and dumped:
                    add(f"{opt.name}", base + [opt.name] + tail,
                        Accept(cmd.dump, opt.checks(True)))
                    add(f"{opt.name}=false", base + [f"{opt.name}=false"] + tail,
                        Accept(cmd.dump, opt.checks(False)))
                add(f"{opt.name}=value", base + [f"{opt.name}=abc"] + tail,
                    Error([], [opt.name]))
                continue
            values = cli_values(opt.rule)
            if opt.spot:
                values = [v for v in values if v[0] in ("nan", "word", "bogus")][:1]
            for vname, text in values:
                value = cli_parse(opt.rule, text)
                args = [opt.name] + [text] * opt.nargs + list(opt.extra)
                if value is REFUSED:
                    exp = Error([], [opt.name])
                else:
                    refused = opt.refuse(value) if opt.refuse else []
                    exp = Error([], refused) if refused else accepted(
                        opt.checks(value) if opt.checks and dumped else [])
                add(f"{opt.name}={vname or 'empty'}", base + args + tail, exp)
                if opt.nargs == 2 and value is not REFUSED:
                    add(f"{opt.name}=({vname}, nan)", base + [opt.name, text, "nan"] + tail,
                        Error([], [opt.name]))
            add(f"{opt.name}:missing-value", base + tail + [opt.name], Error([], [opt.name]))
            good = "1" if not isinstance(opt.rule, Choice) else opt.rule.options[0]
            if isinstance(opt.rule, OneOf):
                good = str(opt.rule.values[0])
            if isinstance(opt.rule, Num) and not opt.rule.contains(1.0):
                good = fmt(opt.rule.lo if opt.rule.integer else opt.rule.hi)
            if opt.nargs == 1 and opt.name not in ("--stance", "--directions", "--step-times") \
                    and not opt.spot:
                add(f"{opt.name}:twice", base + [opt.name, good, opt.name, good] + list(opt.extra)
                    + tail, Error([], [opt.name]))
        add("unknown-option", base + ["--bogus-option"] + tail, Error([], ["--bogus-option"]))
        # Outputs: two naming one file, one naming an input (also through another spelling).
        for i, a in enumerate(cmd.outputs):
            add(f"{a}:missing-value", base + tail + [a], Error([], [a]))
            for b in cmd.outputs[i + 1:]:
                add(f"{a}={b}", base + [a, "{D}/out.dat", b, "{D}/out.dat"], Error([], [a, b]))
                add(f"{a}={b}:alias", base + [a, "{D}/out.dat", b, "{D}/sub/../out.dat"],
                    Error([], [a, b]))
            for iname, iargs in cmd.inputs:
                given = fix(iargs)
                path = given[-1]
                extra = [] if any(path == x for x in base) else given
                add(f"{a}=input:{iname}", base + extra + [a, path], Error([], [a, iname]))
                link = "{D}/link.yaml"
                cases.append(Case(group, f"{group}/{a}=input:{iname}:symlink",
                                  base + extra + [a, link], Error([], [a, iname]), ("none",),
                                  files=dict(files), links={"link.yaml": os.path.basename(path)}))
    for c in cases:
        c.files.setdefault("sub/.keep", b"")
    # Cross-option rules.
    sil = ctx.sil
    pr = [sil, "push-recovery"]
    dumped = "push-print-config" in ctx.features
    tail = ["--print-config"] if dumped else ["--csv", "{D}/missing/out.csv"]
    crosses = [
        ("push-recovery", pr + ["--push-j0", "1", "--push-impulse", "1"] + tail,
         Error([], ["--push-j0", "--push-impulse"])),
        ("push-recovery", pr + ["--transport", "direct", "--startup", "crane"] + tail,
         Error([], ["--startup"])),
        ("push-recovery", pr + ["--transport", "direct", "--candump", "{D}/c.log"] + tail,
         Error([], ["--candump"])),
        ("push-recovery", pr + ["--rate", "100", "--candump", "{D}/c.log"] + tail,
         Error([], ["--candump"])),
        ("push-recovery", pr + ["--rate", "100", "--startup", "crane"] + tail,
         Error([], ["--startup"])),
        ("balance", [sil, "balance", "--push-impulse", "1", "--push-j0", "1", "--csv",
                     "{D}/missing/out.csv"], Error([], ["--push-impulse", "--push-j0"])),
        ("balance", [sil, "balance", "--push-direction", "0", "0", "--csv", "{D}/missing/out.csv"],
         Error([], ["--push-direction"])),
        ("sim", [sil, "sim", "{D}/push_lateral.yaml", "--duration", "2.05"] + (
            ["--print-config"] if "sim-print-config" in ctx.features else
            ["--csv", "{D}/missing/out.csv"]), Error([], ["--duration"])),
        ("sim", [sil, "sim", "--duration", "1"], Error([], ["scenario"])),
        ("sil", [sil, "sil", "--mode", "lockstep", "--csv", "{D}/out.csv", "--topology",
                 "{D}/missing/out.yaml"], Error([], ["--csv"])),
        ("run", [ctx.controller, "run", "--sync-offset-ms", "1", "--topology",
                 "{D}/vcan_topology.yaml"], Error([], ["--sync-offset-ms", "--supervisor"])),
        ("model-summary", [sil, "model-summary", "extra"], Error([], ["extra"])),
        ("print-config", [ctx.controller, "print-config", "extra"], Error([], ["extra"])),
        ("top-level", [sil, "no-such-command"], Error([], ["no-such-command"])),
        ("top-level", [sil, "--bogus-option"], Error([], ["--bogus-option"])),
        ("top-level", [ctx.controller, "no-such-command"], Error([], ["no-such-command"])),
        ("top-level", [ctx.controller, "--bogus-option"], Error([], ["--bogus-option"])),
    ]
    if "sim-print-config" in ctx.features:
        crosses.append(("sim", [sil, "sim", "{D}/push_lateral.yaml", "--duration", "2.1",
                                "--print-config"], Accept("yaml", y("duration_s")(2.1))))
    files["push_lateral.yaml"] = open(ctx.path("sim/scenarios/push_lateral.yaml"), "rb").read()
    for i, (sub, argv, exp) in enumerate(crosses):
        prog = "controller" if argv[0] == ctx.controller else "sil"
        group = f"cli icub-{prog} {sub}" if sub != "top-level" else "cli top-level"
        cases.append(Case(group, f"{group}/cross-{i}", argv, exp, ("none",), files=dict(files)))
    return cases


# ------------------------------------------------------------------------------------------------
# Running and judging.

CRASH = re.compile(r"AddressSanitizer|UndefinedBehaviorSanitizer|LeakSanitizer|runtime error:|"
                   r"terminate called|Segmentation fault|core dumped|std::bad_alloc")


def named(text, name):
    if not name:
        return True
    return re.search(r"(?<![A-Za-z0-9_])" + re.escape(name) + r"(?![A-Za-z0-9_])", text) is not None


@dataclass
class Result:
    case: Case
    verdict: str = ""
    detail: str = ""
    argv: list = field(default_factory=list)
    output: str = ""
    seconds: float = 0.0


def materialize(case, folder):
    os.makedirs(folder)
    for name, data in case.files.items():
        os.makedirs(os.path.dirname(os.path.join(folder, name)), exist_ok=True)
        with open(os.path.join(folder, name), "wb") as f:
            f.write(data)
    for name, target in case.links.items():
        os.symlink(target, os.path.join(folder, name))
    path = os.path.join(folder, case.stem + ".yaml")
    c = case.content
    if isinstance(c, bytes):
        with open(path, "wb") as f:
            f.write(c)
    elif c[0] == "dir":
        os.makedirs(path)
    elif c[0] == "fifo":
        os.mkfifo(path)
    elif c[0] == "path":
        path = c[1]
    return path


def run_case(case, folder, timeout):
    r = Result(case)
    path = materialize(case, folder)
    sub = lambda s: s.replace("{F}", path).replace("{D}", folder)
    r.argv = [sub(a) for a in case.argv]
    start = time.monotonic()
    p = subprocess.Popen(r.argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, start_new_session=True, cwd=folder)
    try:
        out, err = p.communicate(timeout=timeout)
        hung = False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        hung = True
    r.seconds = time.monotonic() - start
    text = (err + out).decode(errors="replace")
    r.output = text
    rc = p.returncode
    exp = case.expect
    if hung:
        r.verdict, r.detail = "hang", f"no exit in {timeout} s"
        return r
    if rc < 0 or CRASH.search(text):
        r.verdict = "crash"
        r.detail = f"signal {-rc}" if rc < 0 else f"exit {rc}: {CRASH.search(text)[0]}"
        return r
    if isinstance(exp, Error):
        names = [sub(n) for n in exp.names]
        any_of = [sub(n) for n in exp.any_of]
        if rc == 0:
            r.verdict, r.detail = "wrong", "exit 0 where an error was expected"
        elif not text.strip():
            r.verdict, r.detail = "unclear", f"exit {rc} without a message"
        elif not all(named(text, n) for n in names) or (any_of and not any(
                named(text, n) for n in any_of)):
            later = [sub(a) for a in case.argv if "missing" in a] + ["pre-flight error"]
            if any(x in text for x in later):
                r.verdict = "wrong"
                r.detail = "accepted: the run went on to a later refusal"
            else:
                r.verdict = "unclear"
                r.detail = f"exit {rc}; expected the message to name {' and '.join(names)}" + (
                    f" and one of {', '.join(any_of)}" if any_of else "")
        else:
            r.verdict = "ok"
        return r
    # Accept.
    if exp.dump == "sentinel":
        want = sub(exp.sentinel)
        if rc != 0 and want in text:
            r.verdict = "ok"
        else:
            r.verdict = "refused" if rc != 0 else "wrong"
            r.detail = f"exit {rc}; expected the run to reach: {want}"
        return r
    ok_rc = (0, 1) if exp.dump in ("rc01", "busload") else (0,)
    if rc not in ok_rc:
        r.verdict, r.detail = "refused", f"exit {rc}"
        return r
    try:
        if exp.dump == "yaml":
            dump = load(out.decode())
        elif exp.dump == "busload":
            dump = json.load(open(os.path.join(folder, "load.json")))
        elif exp.dump in ("interfaces", "faultlist"):
            dump = out.decode().splitlines()
        elif exp.dump == "text":
            dump = out.decode()
        else:
            dump = None
    except (OSError, ValueError, yaml.YAMLError) as e:
        r.verdict, r.detail = "wrong", f"the dump does not read: {e}"
        return r
    for chk in exp.checks:
        try:
            actual = chk.get(dump)
        except (KeyError, IndexError, TypeError):
            r.verdict, r.detail = "wrong", f"{chk.what}: missing in the dump"
            return r
        if not same(actual, chk.want, chk.tol):
            want = "what the case requires" if callable(chk.want) else chk.want
            shown = actual if not isinstance(actual, (dict, list)) else "(a section)"
            shown = str(shown)
            shown = shown if len(shown) < 80 else shown[:77].replace("\n", " ") + "..."
            r.verdict, r.detail = "wrong", f"{chk.what}: dumped {shown}, given {want}"
            return r
    r.verdict = "ok"
    return r


def uncovered_options(ctx):
    """The options each subcommand's --help lists that no case gives: (command, option)."""
    out = []
    for cmd in commands(ctx):
        exe = ctx.sil if cmd.prog == "sil" else ctx.controller
        text = subprocess.run([exe, cmd.sub, "--help"], capture_output=True, text=True,
                              check=False).stdout
        listed = set(re.findall(r"^\s+(--[a-z0-9-]+)", text, re.M))
        covered = {o.name for o in cmd.opts} | set(cmd.outputs)
        covered |= {a for a in (*cmd.dump_args, *cmd.sentinel) if a.startswith("--")}
        covered |= {n for n, _ in cmd.inputs if n.startswith("--")}
        out += [(f"icub-{cmd.prog} {cmd.sub}", o) for o in sorted(listed - covered)]
    return out


def probe_features(ctx):
    for feature, argv in (("push-print-config", [ctx.sil, "push-recovery", "--help"]),
                          ("sim-print-config", [ctx.sil, "sim", "--help"])):
        out = subprocess.run(argv, capture_output=True, text=True, check=False).stdout
        if "--print-config" in out:
            ctx.features.add(feature)


VERDICTS = ["ok", "crash", "hang", "wrong", "unclear", "refused"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sil", required=True)
    ap.add_argument("--controller", required=True)
    ap.add_argument("--source", required=True, help="the repository's folder")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=2.0, help="seconds per case")
    ap.add_argument("--only", default="", help="run the cases whose name matches this regex")
    ap.add_argument("--list", action="store_true", help="print the cases, run nothing")
    ap.add_argument("--keep", action="store_true", help="keep the cases' folders")
    args = ap.parse_args()
    ctx = Context(args)
    probe_features(ctx)
    cases = []
    for ft in (Experiment, Scenario, Topology, Fault, RobotConfig):
        cases += file_cases(ctx, ft(ctx))
    cases += cli_cases(ctx)
    # The robot configuration's rules come from the shipped robot.yaml's comments: it must be what
    # print-config writes (its first two lines aside), or the rules here are stale.
    shipped = open(ctx.path("hil/runtime/robot.yaml")).read().split("\n", 2)[2]
    cases.append(Case("robot-config", "robot-config/shipped-robot.yaml-is-print-config",
                      [ctx.controller, "print-config"],
                      Accept("text", [Check("robot.yaml", lambda t: t.split("\n", 1)[1],
                                            lambda t: t == shipped)]), ("none",)))
    names = [c.name for c in cases]
    dups = {n for n in names if names.count(n) > 1} if len(set(names)) != len(names) else set()
    if dups:
        print(f"malformed_inputs: duplicate case names: {sorted(dups)[:5]}")
        return 2
    if args.only:
        cases = [c for c in cases if re.search(args.only, c.name)]
    pending = [c for c in cases if c.needs and c.needs not in ctx.features]
    runnable = [c for c in cases if c not in pending]
    if args.list:
        for c in cases:
            e = c.expect
            what = ("error naming " + ", ".join(e.names + (["one of " + "/".join(e.any_of)]
                                                           if e.any_of else [])))\
                if isinstance(e, Error) else f"accept ({e.dump}, {len(e.checks)} checks)"
            print(f"{c.name}: {what}{' [pending]' if c in pending else ''}")
        return 0
    work = tempfile.mkdtemp(prefix="malformed-inputs-")
    start = time.monotonic()
    results = []
    try:
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.workers) as pool:
            futures = [pool.submit(run_case, c, os.path.join(work, str(i)), args.timeout)
                       for i, c in enumerate(runnable)]
            results = [f.result() for f in futures]
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    wall = time.monotonic() - start
    import resource
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime)
    report(results, pending, wall, args, work if args.keep else "", cpu)
    failed = [r for r in results if r.verdict != "ok" and r.case.name not in KNOWN_FAILURES]
    missing = uncovered_options(ctx)
    for command, option in missing:
        print(f"[untested] {command} {option}: listed by --help, given by no case")
    return 1 if failed or missing else 0


def report(results, pending, wall, args, kept, cpu=(0.0, 0.0)):
    groups = {}
    for r in results:
        groups.setdefault(r.case.group, []).append(r)
    pend = {}
    for c in pending:
        pend[c.group] = pend.get(c.group, 0) + 1
    width = max([len(g) for g in list(groups) + list(pend)] + [10])
    head = f"{'input':<{width}} {'cases':>6} " + " ".join(f"{v:>7}" for v in VERDICTS) + \
        f" {'known':>6} {'pending':>7} {'cpu s':>6}"
    print(head)
    print("-" * len(head))
    totals = [0] * (len(VERDICTS) + 3)
    for g in sorted(set(groups) | set(pend)):
        rs = groups.get(g, [])
        counts = [sum(1 for r in rs if r.verdict == v and (v == "ok" or r.case.name not in
                                                          KNOWN_FAILURES)) for v in VERDICTS]
        known = sum(1 for r in rs if r.verdict != "ok" and r.case.name in KNOWN_FAILURES)
        row = [len(rs)] + counts + [known, pend.get(g, 0)]
        totals = [a + b for a, b in zip(totals, row)]
        print(f"{g:<{width}} {row[0]:>6} " + " ".join(f"{x:>7}" for x in row[1:-2]) +
              f" {row[-2]:>6} {row[-1]:>7} {sum(r.seconds for r in rs):>6.1f}")
    print("-" * len(head))
    print(f"{'total':<{width}} {totals[0]:>6} " + " ".join(f"{x:>7}" for x in totals[1:-2]) +
          f" {totals[-2]:>6} {totals[-1]:>7}")
    slowest = max(results, key=lambda r: r.seconds, default=None)
    print(f"\n{len(results)} cases in {wall:.1f} s with {args.workers} workers (cpu: this "
          f"script {cpu[0]:.1f} s, the programs {cpu[1]:.1f} s)"
          + (f"; slowest {slowest.seconds:.2f} s ({slowest.case.name})" if slowest else "")
          + (f"; {len(pending)} pending (the programs lack: "
             f"{', '.join(sorted({c.needs for c in pending}))})" if pending else "")
          + (f"; folders kept in {kept}" if kept else ""))
    accepted = [r for r in results if isinstance(r.case.expect, Accept)]
    checked = sum(len(r.case.expect.checks) for r in accepted if r.verdict == "ok")
    print(f"{len(results) - len(accepted)} cases expect an error, {len(accepted)} an acceptance; "
          f"{checked} dumped values compared with the ones given")
    bad = [r for r in results if r.verdict != "ok"]
    if bad:
        print(f"\n{len(bad)} failing case(s):")
    for r in sorted(bad, key=lambda r: (r.verdict, r.case.name)):
        known = " (known)" if r.case.name in KNOWN_FAILURES else ""
        message = " | ".join(line.strip() for line in r.output.strip().splitlines()[:3])
        print(f"[{r.verdict}]{known} {r.case.name}: {r.detail}\n    $ {' '.join(r.argv)}\n"
              f"    {message[:400]}")


if __name__ == "__main__":
    sys.exit(main())
