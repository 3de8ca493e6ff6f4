"""``python -m features analyze`` on good, partial and bad files, run for real."""

import subprocess
import sys

import pytest

from envs import simulate_trial


def analyze(*args):
    return subprocess.run([sys.executable, "-m", "features", "analyze", *map(str, args)], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    path = tmp_path_factory.mktemp("trace") / "knock.csv"
    simulate_trial("plastic", 0.235, 2.0, 6.0, duration_s=0.8, seed=1).to_csv(path)
    return path


def test_good_trace_prints_events_and_mass_and_writes_a_plot(trace, tmp_path):
    out = tmp_path / "plot.png"
    result = analyze(trace, "--stiffness", 38343, "--out", out)
    assert result.returncode == 0, result.stderr
    assert "800 samples at 1000 Hz" in result.stdout
    assert "slip events (d1^2 > 0.01; times from the first sample): 1" in result.stdout
    line = next(l for l in result.stdout.splitlines() if "mass " in l and "kg" in l)
    mass = float(line.split("mass ")[1].split(" kg")[0])
    assert mass == pytest.approx(0.235, rel=0.05)
    assert out.stat().st_size > 0


def test_fs_option_replaces_the_time_column(trace, tmp_path):
    no_time = tmp_path / "force_only.csv"
    lines = trace.read_text().splitlines()
    no_time.write_text("\n".join(l.split(",")[1] for l in lines) + "\n")
    result = analyze(no_time, "--stiffness", 38343, "--fs", 1000)
    assert result.returncode == 0, result.stderr
    assert "800 samples at 1000 Hz" in result.stdout


def test_a_bad_cell_gives_a_partial_result(trace, tmp_path):
    lines = trace.read_text().splitlines()
    lines[401] = "0.401,oops,1,0,0,2,0"
    partial = tmp_path / "partial.csv"
    partial.write_text("\n".join(lines) + "\n")
    result = analyze(partial, "--stiffness", 38343, "--out", tmp_path / "p.png")
    assert result.returncode == 1
    assert "line 402: column fsr_n: 'oops' is not a number" in result.stderr
    assert "400 samples" in result.stdout and "slip events" in result.stdout


@pytest.mark.parametrize(
    "content,message",
    [
        ("a,b\n1,2\n", "has no force column"),
        ("fsr_n\n" + "1\n" * 100, "has no time column"),
        ("time_s,fsr_n\n" + "".join(f"{k * 0.001},1\n" for k in range(10)), "10 usable samples, at least 64"),
        ("time_s,fsr_n\n" + "".join(f"{k * 0.001 + (0.0005 if k > 40 else 0)},1\n" for k in range(200)), "uneven sampling"),
        ("", "is empty"),
    ],
)
def test_bad_files_are_one_line_errors(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    result = analyze(path, "--stiffness", 1000)
    assert result.returncode == 2
    assert message in result.stderr and result.stderr.count("\n") == 1
    assert "Traceback" not in result.stderr


def test_missing_file_and_bad_stiffness(tmp_path):
    result = analyze(tmp_path / "nope.csv", "--stiffness", 1000)
    assert result.returncode == 2 and "cannot read" in result.stderr and "Traceback" not in result.stderr
    result = analyze(tmp_path / "nope.csv", "--stiffness", -5)
    assert result.returncode == 2 and "--stiffness must be > 0" in result.stderr


@pytest.mark.parametrize("name,message", [("plot.txt", "must end in one of"), ("knock.csv", "must end in one of"), (".", "is a folder")])
def test_an_unwritable_plot_name_is_refused_before_the_analysis(trace, name, message):
    before = trace.read_bytes()
    result = analyze(trace, "--stiffness", 38343, "--out", trace.parent / name)
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "slip events" not in result.stdout
    assert trace.read_bytes() == before  # --out naming the trace itself must not overwrite it


@pytest.mark.parametrize(
    "args,message",
    [
        (["--bad-flag"], "error: the following arguments are required: trace, --stiffness (see python -m features analyze --help)"),
        (["x.csv", "--stiffness", "1", "--bad-flag"], "error: unrecognized arguments: --bad-flag (see python -m features --help)"),
        (["x.csv", "--stiffness", "abc"], "error: argument --stiffness: invalid float value: 'abc' (see python -m features analyze --help)"),
    ],
)
def test_a_mistyped_command_is_one_line_as_in_the_other_commands(args, message):
    result = analyze(*args)
    assert result.returncode == 2 and result.stderr == message + "\n" and result.stdout == ""
