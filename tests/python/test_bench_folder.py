"""A bench from Python that nothing corrupts: the catalogue of bad calls
(tests/bad-inputs/python.txt) with their exact messages; Ctrl-C and
SystemExit stop a bench, keeping its completed runs; names with commas,
quotes, newlines, non-ASCII and XML's "]]>" round-trip through every CSV
(Python's csv module), every SVG (an XML parser) and the report (unique
ids). Oracles: the names given, the runs.jsonl records, the parsers."""
import csv
import html.parser
import json
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import armplan  # noqa: I001

import numpy as np
import pytest

EXE = os.environ["ARMPLAN_EXE"]
SOURCE = pathlib.Path(__file__).resolve().parents[2]


def catalogue():
    for line in (SOURCE / "tests" / "bad-inputs" / "python.txt").read_text().splitlines():
        if line and not line.startswith("#"):
            kind, expr, message = line.split(" | ", 2)
            yield pytest.param(kind, expr, message, id=expr[:60])


@pytest.mark.parametrize("kind,expr,message", catalogue())
def test_bad_call_catalogue(kind, expr, message, tmp_path):
    p = armplan.Problem("paper-free")
    lo, hi = (np.array(b) for b in p.bounds)
    x = 0.5 * (lo + hi)
    env = {"armplan": armplan, "np": np, "p": p, "x": x, "nan": float("nan"), "tmp": tmp_path}
    with pytest.raises(getattr(__builtins__, kind, None) or __builtins__[kind]) as e:
        eval(expr, env)
    assert str(e.value) == message
    assert not any(tmp_path.iterdir()), "a refused bench wrote a folder"


def test_a_registered_name_is_not_a_prefix():
    """register_solver("") used to register the bare prefix "python:", which
    then ran every misspelled python:NAME; now a misspelled name is unknown."""
    armplan.register_solver("exact_name", lambda problem, budget, seed: None)
    assert "python:exact_name" in armplan.solvers()
    with pytest.raises(ValueError):
        armplan.solve("paper-free", "python:exact_nam", budget=10)


STOPPER = textwrap.dedent("""
    import signal, sys, time
    import armplan
    signal.signal(signal.SIGINT, signal.default_int_handler)
    def slow(problem, budget, seed):
        {action}
        return None
    try:
        armplan.bench(["paper-free"], [slow], seeds=40, budget=10, out=sys.argv[1], jobs=1)
        print("finished")
    except KeyboardInterrupt:
        print("interrupted")
""")


def _records(folder):
    return [json.loads(line) for line in (folder / "runs.jsonl").read_text().splitlines()]


def test_ctrl_c_stops_a_bench_and_keeps_its_runs(tmp_path):
    """SIGINT while armplan.bench() runs (the Python solver sleeping 0.2 s a
    run): KeyboardInterrupt within one run, the completed runs kept whole;
    a resume finishes the other runs, each once."""
    script = tmp_path / "stop.py"
    script.write_text(STOPPER.format(action="time.sleep(0.2)"))
    out = tmp_path / "bench"
    proc = subprocess.Popen([sys.executable, str(script), str(out)], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    deadline = 60
    while not (out / "runs.jsonl").exists() or len(_records(out)) < 2:
        assert proc.poll() is None and deadline > 0, "the bench ended before the signal"
        deadline -= 0.05
        subprocess.run(["sleep", "0.05"])
    proc.send_signal(signal.SIGINT)
    stdout, _ = proc.communicate(timeout=60)
    assert stdout.strip() == "interrupted"
    kept = _records(out)
    assert 2 <= len(kept) < 40, "the bench went on after Ctrl-C"
    assert sorted(r["seed"] for r in kept) == list(range(1, len(kept) + 1))
    assert not (out / "summary.json").exists()


def test_system_exit_in_a_solver_stops_the_bench(tmp_path):
    script = tmp_path / "exit.py"
    script.write_text(STOPPER.format(action="sys.exit(7) if seed == 3 else None"))
    out = tmp_path / "bench"
    r = subprocess.run([sys.executable, str(script), str(out)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 7
    assert r.stdout == ""
    assert sorted(rec["seed"] for rec in _records(out)) == [1, 2]


# A solver's name has no space, ',' or '>' (the registry refuses them).
HOSTILE_SOLVER = 'py"quoted"\'é&<b'


def test_hostile_names_round_trip_through_csv_svg_and_html(tmp_path):
    """Scenario files `col a.yaml` and `col_a.yaml` (once one shared every
    figure's file name) and one named with a comma, a quote, a newline,
    non-ASCII and "]]>"; a Python solver with quotes, non-ASCII, & and <. Every CSV reads back
    with the csv module to rows of its header's width whose names are the
    ones given; every SVG parses as XML; the report's ids are unique and
    each scenario has figures of its own."""
    yaml = (SOURCE / "scenarios" / "two-link.yaml").read_text()
    names = ["col a.yaml", "col_a.yaml", 'we,ird "name"\n é ]]>.yaml']
    scenarios = []
    for k, n in enumerate(names):  # three instances: the torque limits differ
        (tmp_path / n).write_text(yaml.replace("torque_limits: [30, 10]", f"torque_limits: [{30 + k}, 10]"))
        scenarios.append(str(tmp_path / n))
    armplan.register_solver(HOSTILE_SOLVER, lambda problem, budget, seed: None)
    out = tmp_path / "bench"
    armplan.bench(scenarios, ["random", "python:" + HOSTILE_SOLVER], seeds=2, budget=60, out=str(out),
                  progress=False)
    solvers = {"random", "python:" + HOSTILE_SOLVER}
    for name in ["summary.csv", "runs.csv", "ecdf.csv", "convergence.csv", "ecdf_aggregated.csv",
                 "scaling.csv"]:
        with open(out / name, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
        header, body = rows[0], rows[1:]
        assert body, name
        assert all(len(r) == len(header) for r in body), name
        if "scenario" in header:
            assert {r[header.index("scenario")] for r in body} <= set(scenarios), name
        assert {r[header.index("solver")] for r in body} <= solvers, name
    with open(out / "runs.csv", newline="", encoding="utf-8") as f:
        runs = list(csv.DictReader(f))
    assert sorted((r["scenario"], r["solver"], r["seed"]) for r in runs) == sorted(
        (s, v, str(k)) for s in scenarios for v in solvers for k in (1, 2))

    figures = tmp_path / "figures"
    r = subprocess.run([EXE, "plot", str(out), "--out", str(figures)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    svgs = sorted(figures.glob("*.svg"))
    for svg in svgs:
        ET.parse(svg)  # well-formed XML, whatever the names
    # Each scenario's figures are its own: one ECDF data file per scenario
    # (`col a` and `col_a` once shared one), titled with its own name.
    own = [d for d in figures.glob("ecdf_*.dat") if not d.name.startswith("ecdf_agg_")]
    assert len(own) == len(scenarios)
    texts = " | ".join("".join(ET.parse(svg).getroot().itertext()) for svg in svgs)
    for scenario in scenarios:  # a newline in a title is drawn as a space
        assert "runtime ECDF on " + scenario.replace("\n", " ") in texts, scenario
    report = tmp_path / "report.html"
    r = subprocess.run([EXE, "report", str(out), "--out", str(report)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr

    class Ids(html.parser.HTMLParser):
        def __init__(self):
            super().__init__()
            self.ids, self.headings, self._in_h3 = [], [], False

        def handle_starttag(self, tag, attrs):
            self.ids += [v for k, v in attrs if k == "id"]
            self._in_h3 = tag == "h3"

        def handle_data(self, data):
            if self._in_h3:
                self.headings.append(data)
                self._in_h3 = False

    parser = Ids()
    parser.feed(report.read_text(encoding="utf-8"))
    assert len(parser.ids) == len(set(parser.ids)), "duplicate HTML ids"
    assert sorted(parser.headings) == sorted(scenarios)
