"""Reading and writing MATLAB Fuzzy Logic Toolbox ``.fis`` files.

Seed 001 (sec 4) designs its controller in the toolbox and saves it "as a fuzzy
inference system (FIS) file", which a program then evaluates. :func:`load_fis` and
:func:`loads_fis` read that text format and :func:`dumps_fis` writes it: a ``[System]``
section (``Name``, ``Type``, ``NumInputs``, ``NumOutputs``, ``NumRules``, the methods;
``Version`` optional on reading), one ``[InputN]`` / ``[OutputN]`` section per variable
(``Name``, ``Range``, ``NumMFs``, ``MFk='name':'type',[params]``) and ``[Rules]``.

A rule line gives, per input, the 1-based number of its set (0: don't care, negative:
NOT), a comma, the set per output (0: none), the weight in parentheses and the
connective after the colon (1: AND, 2: OR), e.g. ``1 1, 1 (1) : 1``. Lines that are
blank or start with ``%`` are skipped. Anything else that does not fit raises
:class:`~interact.errors.FisFormatError` with the line where the problem shows: a
missing or extra section or key at the line that declares the count (``NumInputs``,
``NumMFs``, ``NumRules``) or at the section's header, a bad value at its own line.

Numbers are written in the shortest form that reads back to the same float, so
``loads_fis(dumps_fis(system))`` gives a system equal to ``system``. An example file:
docs/design/fis-files.md.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import NoReturn

from interact.errors import ConfigurationError, FisFormatError
from interact.fuzzy.defuzz import DEFUZZ_METHODS
from interact.fuzzy.membership import (
    MEMBERSHIP_TYPES,
    SUGENO_OUTPUT_TYPES,
    MembershipFunction,
    SugenoOutput,
)
from interact.fuzzy.rules import Clause, Rule
from interact.fuzzy.system import (
    AGGREGATION_METHODS,
    AND_METHODS,
    IMPLICATION_METHODS,
    OR_METHODS,
    SUGENO_DEFUZZ_METHODS,
    FuzzySystem,
    Variable,
    check_name,
)

__all__ = ["dumps_fis", "load_fis", "loads_fis"]

_SECTION = re.compile(r"\[(System|Input[1-9]\d*|Output[1-9]\d*|Rules)\]")
_ENTRY = re.compile(r"(\w+)\s*=\s*(.*)")
_QUOTED = re.compile(r"'([^']*)'")
_COUNT = re.compile(r"\d+")
_VECTOR = re.compile(r"\[([^\[\]]*)\]")
_MF = re.compile(r"'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\[\]]*)\]")
_RULE = re.compile(r"([-\d\s]+),([-\d\s]+)\(([^()]*)\)\s*:\s*(\d+)")
_SYSTEM_KEYS = (
    "Name",
    "Type",
    "Version",
    "NumInputs",
    "NumOutputs",
    "NumRules",
    "AndMethod",
    "OrMethod",
    "ImpMethod",
    "AggMethod",
    "DefuzzMethod",
)
_CONNECTIVES = {"1": "and", "2": "or"}


@dataclass
class _Section:
    """One ``[Header]`` block: its header line and its ``Key=value`` entries or rule lines."""

    name: str
    line: int
    entries: dict[str, tuple[str, int]] = field(default_factory=dict)
    rules: list[tuple[str, int]] = field(default_factory=list)


class _Reader:
    """Parser of one ``.fis`` text; every error names ``path`` and a 1-based line."""

    def __init__(self, text: str, path: str):
        self.path = path
        self.sections: dict[str, _Section] = {}
        current: _Section | None = None
        for number, raw in enumerate(text.splitlines(), start=1):
            line = raw.strip()
            if not line or line.startswith("%"):
                continue
            if line.startswith("["):
                header = _SECTION.fullmatch(line)
                if header is None:
                    self.fail(
                        number,
                        f"unknown section {_excerpt(line)} (expected [System], [InputN], "
                        "[OutputN] or [Rules])",
                    )
                name = header.group(1)
                if name in self.sections:
                    self.fail(number, f"[{name}] appears twice")
                current = self.sections[name] = _Section(name, number)
            elif current is None:
                self.fail(number, "expected a [System] section first")
            elif current.name == "Rules":
                current.rules.append((line, number))
            else:
                entry = _ENTRY.fullmatch(line)
                if entry is None:
                    self.fail(
                        number, f"expected Key=value in [{current.name}], got {_excerpt(line)}"
                    )
                key, value = entry.groups()
                if key in current.entries:
                    self.fail(number, f"{key} appears twice in [{current.name}]")
                current.entries[key] = (value.strip(), number)

    def fail(self, line: int, reason: str) -> NoReturn:
        raise FisFormatError(self.path, line, reason)

    def section(self, name: str, declared_at: int, declaration: str) -> _Section:
        if name not in self.sections:
            self.fail(declared_at, f"{declaration}, but the file has no [{name}] section")
        return self.sections[name]

    def value(self, section: _Section, key: str) -> tuple[str, int]:
        if key not in section.entries:
            self.fail(section.line, f"[{section.name}] has no {key}=")
        return section.entries[key]

    def quoted(self, section: _Section, key: str) -> tuple[str, int]:
        value, line = self.value(section, key)
        match = _QUOTED.fullmatch(value)
        if match is None:
            self.fail(line, f"{key} must be a quoted string like 'text', got {_excerpt(value)}")
        return match.group(1), line

    def count(self, section: _Section, key: str) -> tuple[int, int]:
        value, line = self.value(section, key)
        if _COUNT.fullmatch(value) is None:
            self.fail(line, f"{key} must be a whole number, got {_excerpt(value)}")
        return int(value), line

    def numbers(self, text: str, line: int, what: str) -> list[float]:
        try:
            return [float(token) for token in text.replace(",", " ").split()]
        except ValueError:
            self.fail(line, f"{what} must be numbers, got [{_excerpt(text)}]")

    def method(self, section: _Section, key: str, choices: tuple[str, ...]) -> str:
        value, line = self.quoted(section, key)
        if value.lower() not in choices:
            self.fail(line, f"{key}={value!r} is not supported (use one of: {', '.join(choices)})")
        return value.lower()

    def variable(
        self, name: str, declared_at: int, declaration: str, kind: str, n_in: int
    ) -> Variable:
        section = self.section(name, declared_at, declaration)
        allowed = {"Name", "Range", "NumMFs"}
        var_name, name_line = self.quoted(section, "Name")
        range_text, range_line = self.value(section, "Range")
        vector = _VECTOR.fullmatch(range_text)
        bounds = self.numbers(vector.group(1), range_line, "Range") if vector else []
        if len(bounds) != 2:
            self.fail(range_line, f"Range must read [lo hi], got {_excerpt(range_text)}")
        n_mfs, count_line = self.count(section, "NumMFs")
        sugeno_output = kind == "sugeno" and name.startswith("Output")
        types = SUGENO_OUTPUT_TYPES if sugeno_output else MEMBERSHIP_TYPES
        terms: dict[str, MembershipFunction | SugenoOutput] = {}
        for k in range(1, n_mfs + 1):
            key = f"MF{k}"
            allowed.add(key)
            if key not in section.entries:
                self.fail(count_line, f"NumMFs={n_mfs}, but [{name}] has no {key}=")
            text, line = section.entries[key]
            mf = _MF.fullmatch(text)
            if mf is None:
                self.fail(line, f"{key} must read 'name':'type',[params], got {_excerpt(text)}")
            term, mf_type, params = mf.groups()
            if mf_type not in types:
                self.fail(
                    line,
                    f"unknown {'output' if sugeno_output else 'membership function'}"
                    f" type {mf_type!r} (supported: {', '.join(types)})",
                )
            if term in terms:
                self.fail(line, f"set name {term!r} appears twice in [{name}]")
            try:
                check_name(f"{key} name", term)
                function = types[mf_type].from_params(self.numbers(params, line, key))
                if isinstance(function, SugenoOutput):
                    function.coefficients(n_in)
            except ConfigurationError as error:
                self.fail(line, str(error))
            terms[term] = function
        for key, (_, line) in section.entries.items():
            if key not in allowed:
                self.fail(line, f"unexpected key {key} in [{name}] (NumMFs={n_mfs})")
        if not terms:
            self.fail(count_line, f"NumMFs must be at least 1 in [{name}]")
        for term, function in terms.items():
            if isinstance(function, MembershipFunction) and not _fires_within(
                function, bounds[0], bounds[1]
            ):
                line = section.entries[f"MF{list(terms).index(term) + 1}"][1]
                self.fail(
                    line,
                    f"set {term!r} is zero over the whole Range [{bounds[0]:g} {bounds[1]:g}] "
                    f"of [{name}], so it can never fire: move it inside or widen Range",
                )
        try:
            check_name("Name", var_name)
        except ConfigurationError as error:
            self.fail(name_line, str(error))
        try:
            return Variable(var_name, (bounds[0], bounds[1]), terms)
        except ConfigurationError as error:
            self.fail(range_line, str(error))

    def rule(
        self, text: str, line: int, inputs: tuple[Variable, ...], outputs: tuple[Variable, ...]
    ) -> Rule:
        match = _RULE.fullmatch(text)
        if match is None:
            self.fail(line, f"a rule must read like '1 2, 3 (1) : 1', got {_excerpt(text)}")
        ante_text, cons_text, weight_text, connective = match.groups()
        antecedent = self.indices(ante_text, line, inputs, "input", negatable=True)
        consequent = self.indices(cons_text, line, outputs, "output", negatable=False)
        if connective not in _CONNECTIVES:
            self.fail(
                line,
                f"the connective after ':' must be 1 (AND) or 2 (OR), got {_excerpt(connective)}",
            )
        weights = self.numbers(weight_text, line, "the rule weight")
        if len(weights) != 1:
            self.fail(line, f"the rule weight must be one number, got ({_excerpt(weight_text)})")
        try:
            return Rule(tuple(antecedent), tuple(consequent), _CONNECTIVES[connective], weights[0])  # type: ignore[arg-type]
        except ConfigurationError as error:
            self.fail(line, str(error))

    def indices(
        self, text: str, line: int, variables: tuple[Variable, ...], role: str, negatable: bool
    ) -> list[Clause]:
        tokens = text.split()
        if len(tokens) != len(variables) or not all(re.fullmatch(r"-?\d+", t) for t in tokens):
            self.fail(
                line,
                f"a rule needs one whole number per {role} ({len(variables)}), got "
                f"{_excerpt(text.strip())}",
            )
        clauses = []
        for variable, token in zip(variables, tokens, strict=True):
            index = int(token)
            if index == 0:
                continue
            if index < 0 and not negatable:
                self.fail(line, f"negated {role} sets ({index}) are not supported")
            if abs(index) > len(variable.terms):
                self.fail(
                    line,
                    f"rule references set {abs(index)} of {role} {variable.name!r}, "
                    f"which has {len(variable.terms)}",
                )
            clauses.append(Clause(variable.name, variable.term_names[abs(index) - 1], index < 0))
        if not clauses:
            self.fail(line, f"a rule needs at least one {role} set (all are 0)")
        return clauses


def _excerpt(text: str, limit: int = 60) -> str:
    """``text`` quoted for an error message, cut to ``limit`` characters if longer."""
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}... ({len(text)} characters)"


def _fires_within(function: MembershipFunction, lo: float, hi: float) -> bool:
    """Whether ``function`` is above zero somewhere in ``[lo, hi]``.

    Piecewise-linear sets are decided exactly from their vertices (the set is above
    zero strictly between its first and last vertex, and at any vertex of positive
    degree). The smooth ones (Gaussian, bell, sigmoid) are largest over the range at
    their centre clipped into it or at an end of the range (a sigmoid), so those
    points decide them, however narrow the set.
    """
    if lo >= hi:
        return True  # the Range check reports this
    vertices = function.vertices
    if vertices is not None:
        inside = any(lo <= x <= hi and mu > 0.0 for x, mu in vertices)
        return inside or (vertices[0][0] < hi and vertices[-1][0] > lo)
    points = [lo, hi]
    center = getattr(function, "center", None)
    if center is not None:
        points.append(min(max(float(center), lo), hi))
    return any(function.at(x) > 0.0 for x in points)


def loads_fis(text: str, *, path: str = "<string>", resolution: int | None = None) -> FuzzySystem:
    """Read a system from the text of a ``.fis`` file.

    Args:
        text: The file's content.
        path: Shown in error messages.
        resolution: Passed to :class:`~interact.fuzzy.system.FuzzySystem` (the format
            does not store it).

    Raises:
        FisFormatError: The text is not a valid ``.fis``; ``.line`` says where.
    """
    reader = _Reader(text, path)
    if "System" not in reader.sections:
        reader.fail(1, "the file has no [System] section")
    system = reader.sections["System"]
    for key, (_, line) in system.entries.items():
        if key not in _SYSTEM_KEYS:
            reader.fail(
                line, f"unexpected key {key} in [System] (expected: {', '.join(_SYSTEM_KEYS)})"
            )
    name, name_line = reader.quoted(system, "Name")
    kind = reader.method(system, "Type", ("mamdani", "sugeno"))
    n_in, in_line = reader.count(system, "NumInputs")
    n_out, out_line = reader.count(system, "NumOutputs")
    n_rules, rules_line = reader.count(system, "NumRules")
    methods = {
        "and_method": reader.method(system, "AndMethod", AND_METHODS),
        "or_method": reader.method(system, "OrMethod", OR_METHODS),
        "implication": reader.method(system, "ImpMethod", IMPLICATION_METHODS),
        "aggregation": reader.method(system, "AggMethod", AGGREGATION_METHODS),
        "defuzzification": reader.method(
            system, "DefuzzMethod", DEFUZZ_METHODS if kind == "mamdani" else SUGENO_DEFUZZ_METHODS
        ),
    }
    for prefix, count, line in (("Input", n_in, in_line), ("Output", n_out, out_line)):
        for section in reader.sections.values():
            if section.name.startswith(prefix) and int(section.name[len(prefix) :]) > count:
                reader.fail(section.line, f"[{section.name}] found, but Num{prefix}s={count}")
        if count == 0:
            reader.fail(line, f"Num{prefix}s must be at least 1")
    inputs = tuple(
        reader.variable(f"Input{i}", in_line, f"NumInputs={n_in}", kind, n_in)
        for i in range(1, n_in + 1)
    )
    outputs = tuple(
        reader.variable(f"Output{o}", out_line, f"NumOutputs={n_out}", kind, n_in)
        for o in range(1, n_out + 1)
    )
    lines = reader.section("Rules", rules_line, f"NumRules={n_rules}").rules
    if len(lines) > n_rules:
        reader.fail(lines[n_rules][1], f"rule {n_rules + 1} found, but NumRules={n_rules}")
    if len(lines) < n_rules:
        reader.fail(rules_line, f"NumRules={n_rules}, but [Rules] has {len(lines)} rule(s)")
    rules = [reader.rule(text, line, inputs, outputs) for text, line in lines]
    for prefix, variables in (("Input", inputs), ("Output", outputs)):
        seen: set[str] = set()
        for i, variable in enumerate(variables, start=1):
            if variable.name in seen:
                line = reader.sections[f"{prefix}{i}"].entries["Name"][1]
                reader.fail(line, f"{prefix.lower()} name {variable.name!r} appears twice")
            seen.add(variable.name)
    try:
        check_name("Name", name)
    except ConfigurationError as error:
        reader.fail(name_line, str(error))
    return FuzzySystem(
        inputs,
        outputs,
        rules,
        kind=kind,  # type: ignore[arg-type]
        name=name,
        resolution=resolution,
        **methods,
    )


def load_fis(path: str | PathLike[str], *, resolution: int | None = None) -> FuzzySystem:
    """Read a MATLAB Fuzzy Logic Toolbox ``.fis`` file.

    Args:
        path: The file (UTF-8; a byte-order mark is allowed).
        resolution: Passed to :class:`~interact.fuzzy.system.FuzzySystem`.

    Raises:
        FisFormatError: The file is not a valid ``.fis``; ``.line`` says where.
        OSError: The file cannot be read.
    """
    data = Path(path).read_bytes()
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise FisFormatError(
            str(path),
            line,
            f"not UTF-8 text (byte 0x{data[error.start]:02x}); save the file as UTF-8",
        ) from None
    return loads_fis(text, path=str(path), resolution=resolution)


def dumps_fis(system: FuzzySystem) -> str:
    """Write ``system`` as ``.fis`` text, in the toolbox's layout."""
    methods = system.methods
    lines = [
        "[System]",
        f"Name='{system.name}'",
        f"Type='{system.kind}'",
        "Version=2.0",
        f"NumInputs={len(system.inputs)}",
        f"NumOutputs={len(system.outputs)}",
        f"NumRules={len(system.rules)}",
        f"AndMethod='{methods['and_method']}'",
        f"OrMethod='{methods['or_method']}'",
        f"ImpMethod='{methods['implication']}'",
        f"AggMethod='{methods['aggregation']}'",
        f"DefuzzMethod='{methods['defuzzification']}'",
    ]
    for prefix, variables in (("Input", system.inputs), ("Output", system.outputs)):
        for i, variable in enumerate(variables, start=1):
            lines += [
                "",
                f"[{prefix}{i}]",
                f"Name='{variable.name}'",
                f"Range=[{_number(variable.range[0])} {_number(variable.range[1])}]",
                f"NumMFs={len(variable.terms)}",
            ]
            lines += [
                f"MF{k}='{term}':'{f.kind}',[{' '.join(map(_number, f.params))}]"
                for k, (term, f) in enumerate(variable.terms.items(), start=1)
            ]
    lines += ["", "[Rules]"]
    for rule in system.rules:
        antecedent = {c.variable: c for c in rule.antecedent}
        consequent = {c.variable: c for c in rule.consequent}
        ante = [_rule_index(v, antecedent.get(v.name)) for v in system.inputs]
        cons = [_rule_index(v, consequent.get(v.name)) for v in system.outputs]
        connective = 1 if rule.connective == "and" else 2
        lines.append(f"{' '.join(ante)}, {' '.join(cons)} ({_number(rule.weight)}) : {connective}")
    return "\n".join(lines) + "\n"


def _rule_index(variable: Variable, clause: Clause | None) -> str:
    if clause is None:
        return "0"
    index = variable.index(clause.term) + 1
    return str(-index if clause.negated else index)


def _number(value: float) -> str:
    """Shortest text that reads back as ``value``: ``1`` for 1.0, ``0.25``, ``1e-05``."""
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)
