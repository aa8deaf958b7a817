"""Fuzzing the file readers: model files (TOML) and ROSS models (TOML, JSON) with one value
changed to a hostile one, a field removed, or bytes that are no text at all. The contract: a
ModelError (for ROSS a RossImportError, one of them) naming the file and the field, or a model."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import hypothesis.strategies as st
import tomli_w
import tomllib
from fuzzing import NOT_A_NUMBER, check, examples
from hypothesis import given

import mrrotor as mr
from mrrotor.model.ross import RossImportError, read_ross

ROSS = Path(__file__).parent.parent / "fixtures" / "ross"
EXAMPLES = Path(mr.examples.__file__).parent
_COUNTER = itertools.count()

# JSON holds null, NaN and nested tables; TOML holds no null (a removed field stands for it)
HOSTILE = [v for v in NOT_A_NUMBER if isinstance(v, float | bool | str | list | dict) or v is None]
HOSTILE += [-1.0, 0.0, 1e300, 2.5, -3, [[1.0, 2.0]], {"a": 1}, [True], ["x"]]


def _leaves(data, path=()):
    """Every (path, value) of nested tables and lists."""
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(data, list) and data and isinstance(data[0], dict):
        for i, v in enumerate(data):
            yield from _leaves(v, (*path, i))
    else:
        yield path, data


def _set(data, path, value):
    obj = data
    for p in path[:-1]:
        obj = obj[p]
    if value is _REMOVE:
        del obj[path[-1]]
    else:
        obj[path[-1]] = value


_REMOVE = object()


def _fresh(tmp_path_factory, suffix: str) -> Path:
    return tmp_path_factory.getbasetemp() / f"fuzz_{next(_COUNTER)}{suffix}"


@st.composite
def edits(draw, data: dict, null: bool):
    leaves = list(_leaves(data))
    path, old = draw(st.sampled_from(leaves))
    choices = [v for v in HOSTILE if null or v is not None] + [_REMOVE]
    value = draw(st.sampled_from(choices))
    return path, old, value


def _copy(data):
    return json.loads(json.dumps(data))


def _read_edited(tmp_path_factory, data, kind, *, null):
    """One of the files of ``kind`` (their parsed contents by name, the suffix and the writer
    of an edited copy, its reader) with one hostile value, written to a fresh file and read back
    (through ``check``): (the edited field's path, its old value, the new value, the file, what
    the read gave). A model error names the file."""
    files, suffix, dumps, read = kind
    name = data.draw(st.sampled_from(sorted(files)))
    model = _copy(files[name])
    path, old, value = data.draw(edits(model, null=null))
    _set(model, path, value)
    f = _fresh(tmp_path_factory, suffix)
    f.write_text(dumps(model))
    out = check(lambda: read(f))
    if isinstance(out, mr.ModelError):
        assert str(f) in str(out), out  # the file is named, and (check) the field
    return path, old, value, f, out


MODEL_FILES = {n: tomllib.loads((EXAMPLES / f"{n}.toml").read_text()) for n in mr.examples.NAMES}
MODELS = (MODEL_FILES, ".toml", tomli_w.dumps, mr.Rotor.from_toml)


@examples(60)
@given(st.data())
def test_model_files_with_one_hostile_value(tmp_path_factory, data):
    *_, f, out = _read_edited(tmp_path_factory, data, MODELS, null=False)
    if not isinstance(out, mr.ModelError):
        assert isinstance(out, mr.Rotor) and out == mr.Rotor.from_toml(f)


@examples(25)
@given(
    st.one_of(
        st.binary(max_size=200),
        st.text(max_size=200).map(lambda t: t.encode("latin-1", errors="replace")),
        st.sampled_from([b"\xff\xfe\x00", b"format = 1\n\xe9", b"[[shafts]]\nx = = 1", b""]),
    )
)
def test_model_files_that_are_no_model(tmp_path_factory, raw):
    f = _fresh(tmp_path_factory, ".toml")
    f.write_bytes(raw)
    out = check(lambda: mr.Rotor.from_toml(f))
    assert isinstance(out, mr.ModelError) and str(f) in str(out), out


def test_model_file_paths_that_are_no_file(tmp_path):
    for p in (tmp_path, tmp_path / "missing.toml", Path("/dev/null"), Path("/dev/zero")):
        out = check(lambda p=p: mr.Rotor.from_toml(p), refuse="path")
        assert str(p) in str(out)
    for p in ("", None, 3, b"x"):
        check(lambda p=p: mr.Rotor.from_toml(p), refuse="path")


ROSS_FILES = {
    p.name: (tomllib.loads(p.read_text()) if p.suffix == ".toml" else json.loads(p.read_text()))
    for p in sorted(ROSS.iterdir())
    if p.suffix in (".toml", ".json") and ".modal" not in p.name
}
ROSS_MODELS = (ROSS_FILES, ".json", json.dumps, mr.Rotor.from_ross)


@examples(80)
@given(st.data())
def test_ross_models_with_one_hostile_value(tmp_path_factory, data):
    path, old, value, f, out = _read_edited(tmp_path_factory, data, ROSS_MODELS, null=True)
    if isinstance(out, mr.ModelError):
        assert isinstance(out, RossImportError), repr(out)
    strict = (
        isinstance(value, bool | str) and isinstance(old, float | int) and not isinstance(old, bool)
    )
    if strict and path[-1] in READ:
        # a number the import reads that became a boolean or a string is refused, by name
        assert isinstance(out, RossImportError) and str(path[-1]) in str(out), (path, value, out)


READ = {  # the numbers of a ROSS file the import reads (others, like tags, it leaves alone)
    *("L", "idl", "odl", "idr", "odr", "n", "m", "mx", "my", "Ip", "Id", "rho", "E", "G_s"),
    *("Poisson", "alpha", "beta", "axial_force", "torque"),
    *(f"{a}{b}{c}" for a in "kcm" for b in "xy" for c in "xy"),
}


@examples(25)
@given(
    st.one_of(
        st.binary(max_size=200),
        st.sampled_from(
            [
                b"null",
                b"[]",
                b"3",
                b'"rotor"',
                b"{}",
                b'{"parameters": 3}',
                b"\xe9\xe8",
                b"[" * 5000,
            ]
        ),
    ),
    st.sampled_from([".json", ".toml"]),
)
def test_ross_files_that_are_no_model(tmp_path_factory, raw, suffix):
    f = _fresh(tmp_path_factory, suffix)
    f.write_bytes(raw)
    out = check(lambda: read_ross(f))
    assert isinstance(out, RossImportError) and str(f) in str(out), out


def test_ross_paths_that_are_no_file(tmp_path):
    for p in (tmp_path, tmp_path / "missing.json", Path("/dev/null")):
        out = check(lambda p=p: read_ross(p), refuse="path")
        assert isinstance(out, RossImportError) and str(p) in str(out), out
    for p in ("", None, 3):
        check(lambda p=p: read_ross(p), refuse="path")
