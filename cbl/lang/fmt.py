"""The canonical form of a CBL module (``cbl fmt``): idempotent, comments kept.

Layout: one item per line inside blocks, 4-space indents, calls written ``name(args)``,
clauses in a fixed order (actions, state, policy, reward, goal, limit, learn, procedural),
consecutive potentials aligned in columns, a blank line between groups of declarations.

Comments are anchored by source line: a comment that follows code on its line stays at the end
of the output line that came from that source line; a comment on its own line goes right before
the output line of the next construct in the source. A comment within a construct written over
several source lines and formatted on one (a potential's arguments, a ``state`` list, a rule, a
composition, an empty block) ends that one line: it stays with what it was written in.
"""

from __future__ import annotations

from dataclasses import dataclass

from cbl.lang import ast

INDENT = "    "
INTEGER_PARAMS = frozenset({"max_depth", "min_samples_leaf"})


@dataclass(frozen=True)
class _Line:
    key: int | None  # the source line this output line came from
    depth: int
    text: str
    closing: bool = False  # a '}' line: own-line comments before it belong inside the block
    comment: str | None = None  # an end-of-line comment, without its '#'
    end: int | None = None  # the last source line of a construct written on this one line


def format_module(module: ast.Module) -> str:
    lines = _decl_lines(module.decls)
    lines = _place_comments(lines, module.comments)
    out = [(INDENT * ln.depth + ln.text).rstrip() if ln.text else "" for ln in lines]
    _align_comments(out, lines)
    return "\n".join(out) + "\n" if out else ""


def _align_comments(out: list[str], lines: list[_Line]) -> None:
    """End-of-line comments on consecutive lines of one block start in one column."""
    i = 0
    while i < len(lines):
        if lines[i].comment is None:
            i += 1
            continue
        j = i
        while (j < len(lines) and lines[j].comment is not None
               and lines[j].depth == lines[i].depth):
            j += 1
        width = max(len(out[k]) for k in range(i, j))
        for k in range(i, j):
            out[k] = out[k].ljust(width) + "  #" + lines[k].comment  # type: ignore[operator]
        i = j


# --- values and actions -------------------------------------------------------------------


def format_number(v: float, integer: bool = False) -> str:
    """``integer``: whole values without a decimal point (counts, rewards)."""
    if integer and float(v).is_integer() and abs(v) <= 2**53:  # exact as a float up to there
        return str(int(v))
    return repr(float(v))


def format_value(v: ast.Value, integer: bool = False) -> str:
    if isinstance(v, ast.Number):
        return format_number(v.value, integer)
    if isinstance(v, ast.Vector):
        return "[" + ", ".join(format_number(x) for x in v.items) + "]"
    if isinstance(v, ast.String):
        return format_string(v.value)
    if isinstance(v, ast.NameList):
        return "[" + ", ".join(n.text for n in v.items) + "]"
    return v.text


def format_string(s: str) -> str:
    body = (s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
            .replace("\t", "\\t"))
    return f'"{body}"'


def format_args(args: tuple[ast.Arg, ...]) -> str:
    return ", ".join(f"{a.name.text} = {format_value(a.value, a.name.text in INTEGER_PARAMS)}"
                     for a in args)


def format_call(c: ast.Call) -> str:
    alias = f" as {c.alias.text}" if c.alias else ""
    return f"{c.potential.text}({', '.join(a.text for a in c.args)}){alias}"


def format_action(a: ast.Action) -> str:
    if isinstance(a, ast.Ref):
        return a.name.text
    if isinstance(a, ast.Call):
        return format_call(a)
    return " <| ".join(format_action(p) for p in a.parts)


def format_pattern(p: ast.Pattern) -> str:
    return "(" + ", ".join(s.text for s in p.symbols) + ")"


# --- declarations -------------------------------------------------------------------------


def _key(span) -> int | None:
    return span.line if span is not None and span.line > 0 else None


def _end(span) -> int | None:
    return span.end_line if span is not None and span.end_line > 0 else None


def _group(d: ast.Decl) -> str:
    if isinstance(d, (ast.RobotDecl, ast.ImportDecl)):
        return "header"
    return "potential" if isinstance(d, ast.PotentialDecl) else "block"


def _decl_lines(decls: tuple[ast.Decl, ...]) -> list[_Line]:
    lines: list[_Line] = []
    i = 0
    while i < len(decls):
        d = decls[i]
        if lines and (_group(d) == "block" or _group(d) != _group(decls[i - 1])):
            lines.append(_Line(None, 0, ""))
        if isinstance(d, ast.PotentialDecl):
            j = i
            while j < len(decls) and isinstance(decls[j], ast.PotentialDecl):
                j += 1
            lines += _potential_lines(decls[i:j])  # type: ignore[arg-type]
            i = j
            continue
        if isinstance(d, ast.RobotDecl):
            lines.append(_Line(_key(d.span), 0, f"robot {d.name.text}"))
        elif isinstance(d, ast.ImportDecl):
            lines.append(_Line(_key(d.span), 0, f"import {format_string(d.path.value)}"))
        elif isinstance(d, ast.ProgramDecl):
            lines += _program_lines(d)
        else:
            lines += _experiment_lines(d)
        i += 1
    return lines


def _potential_lines(run: tuple[ast.PotentialDecl, ...]) -> list[_Line]:
    name_w = max(len(p.name.text) for p in run)
    types = [f"{p.cit.text} -> {p.cot.text}" for p in run]
    types_w = max(len(t) for t in types)
    return [_Line(_key(p.span), 0,
                  f"potential {p.name.text.ljust(name_w)} : {t.ljust(types_w)} = "
                  f"{p.kind.text}({format_args(p.args)})", end=_end(p.span))
            for p, t in zip(run, types)]


def _block(head: str, key, end, depth: int, body: list[_Line]) -> list[_Line]:
    if not body:
        return [_Line(key, depth, head + " {}", end=end)]
    return [_Line(key, depth, head + " {"), *body, _Line(end, depth, "}", closing=True)]


def _clause_spans(d: ast.ProgramDecl) -> dict[str, object]:
    out: dict[str, object] = {}
    for kind, span in d.clauses:
        out.setdefault(kind, span)
    return out


def _program_lines(d: ast.ProgramDecl) -> list[_Line]:
    spans = _clause_spans(d)
    body: list[_Line] = []
    if d.actions:
        s = spans.get("actions")
        body += _block("actions", _key(s), _end(s), 1,
                       [_Line(_key(a.span), 2, format_action(a), end=_end(a.span))
                        for a in d.actions])
    if d.state:
        s = spans.get("state") or d.state[0].span
        body.append(_Line(_key(s), 1, "state (" + ", ".join(n.text for n in d.state) + ")",
                          end=_end(s)))
    if d.policy is not None:
        s = spans.get("policy")
        rules = [_Line(_key(r.span), 2, f"{format_pattern(r.pattern)} => "
                                        f"{format_action(r.action)}", end=_end(r.span))
                 for r in d.policy]
        body += _block("policy", _key(s), _end(s), 1, rules)
    for r in d.rewards:
        body.append(_Line(_key(r.span), 1, f"reward {format_number(r.value.value, True)} at "
                                           f"{format_pattern(r.pattern)}", end=_end(r.span)))
    for g in d.goals:
        body.append(_Line(_key(g.span), 1, f"goal {format_pattern(g)}", end=_end(g.span)))
    if d.limit is not None:
        body.append(_Line(_key(d.limit.span), 1, f"limit {format_number(d.limit.value, True)}"))
    for word, spec in (("learn", d.learn), ("procedural", d.procedural)):
        if spec is not None:
            body.append(_Line(_key(spec.span), 1,
                              f"{word} {spec.kind.text}({format_args(spec.args)})",
                              end=_end(spec.span)))
    return _block(f"program {d.name.text}", _key(d.span), _end(d.span), 0, body)


def _experiment_lines(d: ast.ExperimentDecl) -> list[_Line]:
    body: list[_Line] = []
    if d.program is not None:
        body.append(_Line(_key(d.program.span), 1, f"program {d.program.text}"))
    if d.trials is not None:
        body.append(_Line(_key(d.trials.span), 1, f"trials {format_number(d.trials.value, True)}"))
    for st in d.stages:
        inner: list[_Line] = []
        for word, names in (("scenes", st.scenes), ("only", st.only)):
            if names:
                inner.append(_Line(_key(names[0].span), 2,
                                   f"{word} " + ", ".join(n.text for n in names),
                                   end=_end(names[-1].span)))
        head = f"stage {format_number(st.episodes.value, True)} episodes"
        body += _block(head, _key(st.span), _end(st.span), 1, inner)
    return _block(f"experiment {d.name.text}", _key(d.span), _end(d.span), 0, body)


# --- comments -----------------------------------------------------------------------------


def _place_comments(lines: list[_Line], comments: tuple[ast.Comment, ...]) -> list[_Line]:
    if not comments:
        return lines
    trailing: dict[int, list[str]] = {}
    before: dict[int, list[ast.Comment]] = {}
    at_end: list[ast.Comment] = []
    last_with_key = {ln.key: i for i, ln in enumerate(lines) if ln.key is not None}
    keys = sorted(last_with_key)
    first_with_key: dict[int, int] = {}
    for i, ln in enumerate(lines):
        if ln.key is not None:
            first_with_key.setdefault(ln.key, i)
    spanning = [(ln.key, ln.end, i) for i, ln in enumerate(lines)
                if ln.key is not None and ln.end is not None and ln.end > ln.key]
    for c in comments:
        line = c.span.line
        if line in last_with_key:
            trailing.setdefault(last_with_key[line], []).append(c.text)
            continue
        within = [i for key, end, i in spanning if key < line <= end]
        if within:  # inside a construct now written on one line: at that line's end
            trailing.setdefault(within[-1], []).append(c.text)
            continue
        nxt = next((k for k in keys if k > line), None)
        if nxt is None:
            at_end.append(c)
        else:
            before.setdefault(first_with_key[nxt], []).append(c)
    out: list[_Line] = []
    for i, ln in enumerate(lines):
        for c in before.get(i, ()):
            out.append(_Line(None, ln.depth + (1 if ln.closing else 0), "#" + c.text))
        if i in trailing:
            ln = _Line(ln.key, ln.depth, ln.text, ln.closing, " #".join(trailing[i]))
        out.append(ln)
    out += [_Line(None, 0, "#" + c.text) for c in at_end]
    return out
