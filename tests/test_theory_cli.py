"""python -m theory: the demos, the system file, and the refusals (nothing executed)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from theory.__main__ import main
from theory.numeric import numeric_system
from theory.parse import UnsafeExpressionError, parse_expression

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "theory" / "files" / "pendulum.toml"

BASE = """
states = ["x"]
order = 2
drift = [{drift}]
input_matrix = [{P}]
output = ["x + sin(x)/2"]
[parameters]
g = {g}
c = 0.4
[run]
x0 = [[0.3], [0.0]]
y0 = [0.2]
t_final = {t_final}
"""


def system_file(tmp_path, drift='"-g*sin(x) - c*x__1"', P='["2 + cos(x)"]', g="9.81",
                t_final="2.0"):
    path = tmp_path / "system.toml"
    path.write_text(BASE.format(drift=drift, P=P, g=g, t_final=t_final))
    return path


def run(args, capsys):
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_the_readme_example_file_runs(tmp_path, capsys):
    code, out, _ = run(["check", EXAMPLE, "--out", tmp_path], capsys)
    assert code == 0
    assert "Theorem 3.3, law (3.8) corrected, gains (3.0, 2.0): holds" in out
    assert "Theorem 3.1" in out and ": holds;" in out
    assert "inf ‖e‖ = 6.28319" in out                # Δ = 2π moves g by exactly 2π
    assert {p.name for p in tmp_path.iterdir()} >= {"theorem31.csv", "theorem32.csv",
                                                      "errors.png"}


@pytest.mark.parametrize("name", ["pendulum", "first_order"])
def test_demo(name, capsys):
    code, out, _ = run(["demo", name, "--t-final", "3"], capsys)
    assert code == 0 and out.count(": holds") >= 2


def test_demo_with_a_shift_and_its_bound(capsys):
    code, out, _ = run(["demo", "two_link_arm", "--t-final", "2"], capsys)
    assert code == 0 and "≥ a = 1.2: holds" in out


@pytest.mark.parametrize("payload", [
    "__import__('os').system('touch {s}')",
    "().__class__.__bases__[0].__subclasses__()",
    "(lambda: __import__('os').system('touch {s}'))()",
    "[__import__('os').system('touch {s}') for _ in [0]][0]",
    "open('{s}', 'w')",
    "x.__class__",
    "9**9**9**9",
    "2**1000",
    "g if x else c",
    "'a' * 3",
])
def test_unsafe_expressions_are_refused_and_nothing_runs(tmp_path, capsys, payload):
    sentinel = tmp_path / "SENTINEL"
    expr = payload.format(s=sentinel).replace('"', "'")
    code, _, err = run(["check", system_file(tmp_path, drift=f'"{expr}"')], capsys)
    assert code == 2 and err.startswith("error: drift[0]:")
    assert not sentinel.exists()


@pytest.mark.parametrize("kwargs, field", [
    (dict(drift='"-k*sin(x)"'), "drift[0]: name 'k' is not declared"),
    (dict(P='["1", "2"]'), "input_matrix: expected 1 rows of 1 expressions"),
    (dict(P='["0*x"]'), "singular for every x"),
    (dict(g='"heavy"'), "parameters.g: expected a finite number"),
    (dict(t_final="-1"), "run.t_final"),
    (dict(drift='"-g*sin(x) - c*x__1", "0"'), "drift: 2 entries; expected 1"),
])
def test_bad_files_exit_2_naming_the_field(tmp_path, capsys, kwargs, field):
    code, _, err = run(["check", system_file(tmp_path, **kwargs)], capsys)
    assert code == 2 and field in err


def test_order_zero_and_a_law_with_the_lth_derivative(tmp_path, capsys):
    bad = tmp_path / "zero.toml"
    bad.write_text(EXAMPLE.read_text().replace("order = 2", "order = 0"))
    code, _, err = run(["check", bad], capsys)
    assert code == 2 and "order: expected an integer l from 1 to 6" in err
    law = tmp_path / "law.toml"
    law.write_text('law = ["ystar1__2 - x"]\n')
    code, _, err = run(["check", EXAMPLE, "--law", law], capsys)
    assert code == 2 and "y*^(2)" in err
    law.write_text('law = ["-3*(x - ystar1) - 2*x__1"]\n')
    code, out, _ = run(["check", EXAMPLE, "--law", law], capsys)
    assert code == 0 and "the file's law" in out


def test_a_numeric_stop_exits_3(tmp_path, capsys):
    # ẍ = x³ + u with a law that cannot hold x: finite escape
    path = system_file(tmp_path, drift='"x**3 * 100"', t_final="20.0")
    law = tmp_path / "law.toml"
    law.write_text('law = ["0"]\n')
    code, _, err = run(["check", path, "--law", law], capsys)
    assert code == 3 and "stopped" in err


def test_parser_builds_exact_sympy():
    x = sp.Symbol("x")
    e = parse_expression("0.4*x**2 - sin(x)/3 + 1e-3", {"x": x}, "f")
    assert e == sp.Rational(2, 5) * x**2 - sp.sin(x) / 3 + sp.Rational(1, 1000)
    with pytest.raises(UnsafeExpressionError, match="at most 2000"):
        parse_expression("x+" * 1001 + "x", {"x": x}, "f")


def test_command_line_entry_point():
    r = subprocess.run([sys.executable, "-m", "theory", "demo", "nope"], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 2 and "NAME: expected one of" in r.stderr
    r = subprocess.run([sys.executable, "-m", "theory", "--help"], capture_output=True,
                       text=True, cwd=ROOT)
    assert r.returncode == 0 and "check" in r.stdout and "demo" in r.stdout


def test_why_the_default_law_is_the_damped_one():
    """(3.8) with y*^(l) dropped escapes in finite time on the two-link arm (the README's
    reason for the damped default); the damped law runs the same 5 s."""
    from theory import drop_feedforward, untrackable_target
    from theory.examples import two_link_arm
    from theory.laws import damped_law
    ex = two_link_arm()
    s = ex.system
    weak = drop_feedforward(s, s.tracking_law(ex.gains))
    cx = untrackable_target(s, weak, ex.x0, ex.y0, 5.0, ex.parameter_values)
    assert cx.status == "step_size" and cx.integration.t_stop < 5.0
    ok = untrackable_target(s, damped_law(s, ex.gains, ex.gains), ex.x0, ex.y0, 5.0,
                            ex.parameter_values)
    assert ok.ok


# --- the arm's form (4.1) in a file ---------------------------------------------------------

DYNAMICS = ROOT / "theory" / "files" / "pendulum_dynamics.toml"


def test_a_file_in_the_form_41_is_the_same_system_and_gives_the_same_run(capsys):
    """theory/files/pendulum_dynamics.toml writes pendulum.toml's system as A ẍ + B = u:
    P = A⁻¹ and f̃ = −A⁻¹B agree, the system keeps A and B, and the check prints the same
    Theorem 3.1 run."""
    import numpy as np

    from theory.systemfile import load_system_file
    a, b = load_system_file(EXAMPLE), load_system_file(DYNAMICS)
    assert b.system.bias is not None and a.system.bias is None
    na = numeric_system(a.system, a.parameter_values)
    nb = numeric_system(b.system, b.parameter_values)
    for x, dx in np.random.default_rng(5).uniform(-3, 3, (5, 2)):
        jet = np.array([[x], [dx]])
        assert np.allclose(na.input_matrix([x]), nb.input_matrix([x]), rtol=1e-12)
        assert np.allclose(na.drift(jet), nb.drift(jet), rtol=1e-12, atol=1e-12)
    code_a, out_a, _ = run(["check", EXAMPLE], capsys)
    code_b, out_b, _ = run(["check", DYNAMICS], capsys)
    assert code_a == code_b == 0
    # the same line but for the deviations, which are rounding (1e-11: the two forms round
    # differently): the same words and numbers, and every number that differs below 1e-8
    from paper_figures.claims.reproducibility import skeleton
    line_a, line_b = (next(ln for ln in out.splitlines() if ln.startswith("Theorem 3.1"))
                      for out in (out_a, out_b))
    assert skeleton(line_a) == skeleton(line_b)
    numbers = [re.findall(r"\d+(?:\.\d+)?(?:e-?\d+)?", ln) for ln in (line_a, line_b)]
    for x, y in zip(*numbers):
        assert x == y or max(float(x), float(y)) < 1e-8, (x, y, line_a, line_b)
    assert "Theorem 3.3, law (3.8) corrected, gains (3.0, 2.0): holds" in out_b


FORM_41 = """
states = ["x"]
order = 2
{dynamics}
output = ["x"]
[parameters]
m = 2.0
"""


@pytest.mark.parametrize("dynamics, field", [
    ('mass_matrix = [["m"]]\nbias = ["0"]\ndrift = ["0"]\ninput_matrix = [["1"]]', "either drift"),
    ('mass_matrix = [["m"]]', "one pair complete"),
    ('drift = ["0"]', "one pair complete"),
    ('output2 = 1', "unknown fields"),
    ('mass_matrix = [["m", "0"]]\nbias = ["0"]', "mass_matrix: expected 1 rows of 1"),
    ('mass_matrix = [["m"]]\nbias = ["0", "1"]', "bias: 2 entries; expected 1"),
    ('mass_matrix = [["m + x__1"]]\nbias = ["0"]', "mass_matrix"),
    ('mass_matrix = [["0*m"]]\nbias = ["0"]', "singular for every x"),
])
def test_bad_form_41_files_exit_2_naming_the_field(tmp_path, capsys, dynamics, field):
    path = tmp_path / "arm.toml"
    path.write_text(FORM_41.format(dynamics=dynamics))
    code, _, err = run(["check", path], capsys)
    assert code == 2 and field in err, err
