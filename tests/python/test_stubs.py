"""The type stubs (drcmpc/__init__.pyi, study.pyi) name exactly the module's public API, and every
public class, function and method carries a docstring."""
import ast
import inspect
import pathlib

import drcmpc

PACKAGE = pathlib.Path(drcmpc.__file__).parent


def _stub_api(path):
    tree = ast.parse(path.read_text())
    functions, classes = set(), {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            functions.add(node.name)
        elif isinstance(node, ast.ClassDef):
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
            members |= {n.target.id for n in node.body
                        if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
            classes[node.name] = {m for m in members if not m.startswith("_")}
    return functions, classes


def _public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_the_stubs_match_the_extension():
    functions, classes = _stub_api(PACKAGE / "__init__.pyi")
    assert functions == {"fixture_model", "simulate", "train"}
    exported = {n for n in drcmpc.__all__ if n not in ("__version__", "study")}
    assert set(classes) | functions == exported
    for name, members in classes.items():
        cls = getattr(drcmpc, name)
        if issubclass(cls, BaseException):  # an instance attribute, set where it is raised
            assert members == {"field"}
            try:
                drcmpc.Planner("nmpc").plan(ego=[0, 0.5, 0, -1])
            except cls as e:
                assert e.field == "ego.v"
            continue
        assert members == _public(cls), (name, members ^ _public(cls))


def test_the_study_stub_matches_study():
    functions, classes = _stub_api(PACKAGE / "study.pyi")
    assert functions == {"load"} and set(classes) == {"Study"}
    s = drcmpc.study.Study
    declared = classes["Study"]
    methods = {n for n, _ in inspect.getmembers(s) if not n.startswith("_")}
    assert methods <= declared, methods - declared
    assert {"rows", "mmd", "manifest", "runs", "summary", "directory"} <= declared


def _explained(obj, name):
    """True when the docstring says more than pybind11's generated signature line."""
    lines = [line for line in (obj.__doc__ or "").splitlines() if line.strip()]
    text = [line for line in lines if not line.lstrip().startswith(f"{name}(")]
    return bool(text)


def test_everything_public_has_a_docstring():
    missing = []
    for name in drcmpc.__all__:
        obj = getattr(drcmpc, name)
        if name == "__version__":
            continue
        if not _explained(obj, name):
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            for member, value in vars(obj).items():
                if member.startswith("_") or isinstance(value, property):
                    continue
                if callable(value) and not _explained(value, member):
                    missing.append(f"{name}.{member}")
    assert not missing, missing
