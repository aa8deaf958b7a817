"""The Python model classes against the core's JSON Schema (the one source of the model's
fields): every class reachable from ``Rotor`` is paired with the Rust spec type at the same place
(through the tagged unions by their tag), and for every field the name, the JSON types (number,
integer, string, boolean, array with its items, object, null, and the literal values), whether
it is required and its default must agree. Any drift fails with the class and the field."""

from __future__ import annotations

import json
import math

import pytest
from pydantic import BaseModel

import mrrotor as mr
from mrrotor import _core
from mrrotor.model import bearings, contact, control, mr_devices, parts, rotor


def _rust_schema() -> dict:
    return json.loads(_core.model_schema())


def _resolve(node, defs: dict):
    """A schema node with its `$ref` followed (the referenced schema, with the node's own keys
    such as a default or a description on top)."""
    while isinstance(node, dict) and "$ref" in node:
        own = {k: v for k, v in node.items() if k != "$ref"}
        node = {**defs[node["$ref"].split("/")[-1]], **own}
    return node


def _properties(node, defs: dict) -> tuple[dict, set]:
    """Properties and required names of an object schema, merging `$ref` and `allOf` parts (an
    internally tagged variant is its tag plus the referenced struct)."""
    props: dict = {}
    required: set = set()
    if isinstance(node, dict):
        if "$ref" in node:
            p, r = _properties(defs[node["$ref"].split("/")[-1]], defs)
            props.update(p)
            required |= r
        for part in node.get("allOf", []):
            p, r = _properties(part, defs)
            props.update(p)
            required |= r
        props.update(node.get("properties", {}))
        required |= set(node.get("required", []))
    return props, required


def _is_object(node, defs: dict) -> bool:
    node = _resolve(node, defs)
    if not isinstance(node, dict):
        return False
    if "properties" in node or node.get("type") == "object":
        return True
    return any(_is_object(p, defs) for p in node.get("allOf", []))


def _branches(node, defs: dict) -> list:
    """The alternatives of a union (anyOf / oneOf / a list of types), flattened."""
    node = _resolve(node, defs)
    if isinstance(node, dict):
        for key in ("anyOf", "oneOf"):
            if key in node:
                return [b for part in node[key] for b in _branches(part, defs)]
        if "allOf" in node and len(node["allOf"]) == 1 and len(node) == 1:
            return _branches(node["allOf"][0], defs)
        if isinstance(node.get("type"), list) and "enum" not in node:
            return [{**node, "type": t} for t in node["type"]]
    return [node]


def _types(node, defs: dict) -> frozenset:
    """The JSON types a value may have: 'number', 'integer', 'string', 'boolean', 'null',
    'object', ('array', item types) and ('literal', value) for every allowed constant."""
    out = set()
    for b in _branches(node, defs):
        if b is True or b == {}:
            out.add("any")
        elif _is_object(b, defs):
            out.add("object")
        elif "const" in b:
            out.add(("literal", json.dumps(b["const"])))
        elif "enum" in b:
            out.update(("literal", json.dumps(v)) if v is not None else "null" for v in b["enum"])
        elif b.get("type") == "array":
            out.add(("array", _types(b["items"], defs) if "items" in b else frozenset({"any"})))
        elif "type" in b:
            out.add(b["type"])
        else:
            out.add("any")
    return frozenset(out)


def _objects(node, defs: dict) -> list:
    """The object alternatives of a field (also inside arrays), each as its schema."""
    out = []
    for b in _branches(node, defs):
        if _is_object(b, defs):
            out.append(b)
        elif isinstance(b, dict) and b.get("type") == "array" and "items" in b:
            out.extend(_objects(b["items"], defs))
    return out


def _tag(node, defs: dict) -> tuple[str, str] | None:
    """(name, value) of the constant property that tags an object alternative."""
    props, _ = _properties(node, defs)
    for name, p in props.items():
        p = _resolve(p, defs)
        if isinstance(p, dict) and isinstance(p.get("const"), str):
            return name, p["const"]
    return None


_MISSING = object()


def _default(field_schema: dict, required: bool, types: frozenset):
    """The default of a field. A field that is neither required nor given a default in the
    schema has serde's default of its type: null for an `Option`, [] for a `Vec` (the schema
    leaves out a default that serialization would skip)."""
    if "default" in field_schema:
        return field_schema["default"]
    if required:
        return _MISSING
    if "null" in types:
        return None
    if any(isinstance(t, tuple) and t[0] == "array" for t in types):
        return []
    return _MISSING


def _same_default(a, b) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        return (
            isinstance(a, int | float)
            and isinstance(b, int | float)
            and not isinstance(a, bool)
            and not isinstance(b, bool)
            and (a == b or (math.isnan(a) and math.isnan(b)))
        )
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same_default(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same_default(a[k], b[k]) for k in a)
    return a == b and type(a) is type(b)


def _python_schema() -> dict:
    return mr.Rotor.model_json_schema(mode="validation")


def _py_class(defname: str, classes: dict) -> type[BaseModel]:
    return classes[defname]


def _pair_classes():
    """Walk both schemas from the rotor down: [(class, Python schema, Rust schema, path)]."""
    py = _python_schema()
    rs = _rust_schema()
    py_defs, rs_defs = py.get("$defs", {}), rs.get("$defs", {})
    classes = _model_classes()
    by_title = {c.__name__: c for c in classes}
    pairs = []
    seen = set()

    def visit(py_node, rs_node, cls, path):
        if cls in seen:
            return
        seen.add(cls)
        pairs.append((cls, py_node, rs_node, path))
        py_props, _ = _properties(py_node, py_defs)
        rs_props, _ = _properties(rs_node, rs_defs)
        for name, p in py_props.items():
            if name not in rs_props:
                continue  # reported by the field check
            py_objs = _objects(p, py_defs)
            rs_objs = _objects(rs_props[name], rs_defs)
            if not py_objs or not rs_objs:
                continue
            if len(py_objs) == 1 and len(rs_objs) == 1:
                matched = [(py_objs[0], rs_objs[0])]
            else:
                rs_by_tag = {_tag(o, rs_defs): o for o in rs_objs}
                matched = []
                for o in py_objs:
                    t = _tag(o, py_defs)
                    assert t in rs_by_tag, (
                        f"{path}.{name}: tag {t} of the Python model not in the schema"
                    )
                    matched.append((o, rs_by_tag[t]))
                py_tags = {_tag(o, py_defs) for o in py_objs}
                assert py_tags == set(rs_by_tag), (
                    f"{path}.{name}: tags {sorted(map(str, py_tags))} (Python) != "
                    f"{sorted(map(str, rs_by_tag))} (Rust)"
                )
            for po, ro in matched:
                title = _resolve(po, py_defs).get("title")
                sub = by_title.get(title)
                assert sub is not None, f"{path}.{name}: no model class for {title}"
                visit(po, ro, sub, f"{path}.{name}")

    visit(py, rs, mr.Rotor, "Rotor")
    return pairs, py_defs, rs_defs


def _model_classes() -> list[type[BaseModel]]:
    """Every concrete model class of the model modules."""
    out = []
    for module in (parts, bearings, contact, control, mr_devices, rotor):
        for value in vars(module).values():
            if (
                isinstance(value, type)
                and issubclass(value, BaseModel)
                and value.__module__ == module.__name__
                and not value.__name__.startswith("_")
            ):
                out.append(value)
    return out


PAIRS, PY_DEFS, RS_DEFS = _pair_classes()


def test_every_model_class_has_its_rust_spec():
    paired = {cls for cls, *_ in PAIRS}
    # base classes that no field names (their subclasses are checked)
    bases = {cls for cls in _model_classes() if any(cls in c.__mro__[1:] for c in paired)}
    missing = [c.__name__ for c in _model_classes() if c not in paired and c not in bases]
    assert not missing, f"model classes the schema walk does not reach: {missing}"


@pytest.mark.parametrize(
    "cls, py_node, rs_node, path", PAIRS, ids=[p[3] + ":" + p[0].__name__ for p in PAIRS]
)
def test_fields_agree(cls, py_node, rs_node, path):
    py_props, py_req = _properties(py_node, PY_DEFS)
    rs_props, rs_req = _properties(rs_node, RS_DEFS)
    where = f"{cls.__name__} ({path})"
    assert set(py_props) == set(rs_props), (
        f"{where}: fields only in Python {sorted(set(py_props) - set(rs_props))}, "
        f"only in Rust {sorted(set(rs_props) - set(py_props))}"
    )
    tag = _tag(rs_node, RS_DEFS)
    problems = []
    for name in sorted(py_props):
        p, r = py_props[name], rs_props[name]
        if tag is not None and name == tag[0]:
            # the tag: required in the file, filled in by the Python class
            if _tag(py_node, PY_DEFS) != tag:
                problems.append(f"{name}: tag {_tag(py_node, PY_DEFS)} != {tag}")
            continue
        pt, rt = _types(p, PY_DEFS), _types(r, RS_DEFS)
        if pt != rt:
            problems.append(
                f"{name}: types {sorted(map(str, pt))} (Python) != {sorted(map(str, rt))} (Rust)"
            )
        preq, rreq = name in py_req, name in rs_req
        if preq != rreq:
            problems.append(f"{name}: required {preq} (Python) != {rreq} (Rust)")
        pd, rd = _default(p, preq, pt), _default(r, rreq, rt)
        if (pd is _MISSING) != (rd is _MISSING) or (
            pd is not _MISSING and not _same_default(pd, rd)
        ):
            show = lambda d: "none" if d is _MISSING else repr(d)  # noqa: E731
            problems.append(f"{name}: default {show(pd)} (Python) != {show(rd)} (Rust)")
    assert not problems, f"{where}:\n  " + "\n  ".join(problems)


def test_union_tags_come_from_the_schema():
    tags = set()
    for node in [RS_DEFS[k] for k in RS_DEFS]:
        branches = node.get("oneOf", []) + node.get("anyOf", [])
        for b in branches:
            t = _tag(b, RS_DEFS)
            if t is not None and len(branches) > 1:
                tags.add(t[1])
    assert {"linear", "short", "mr", "tabulated", "squeeze_film_damper", "finite"} <= tags
    assert tags <= parts._UNION_TAGS
