# SPDX-License-Identifier: Apache-2.0
"""epclutch report in a real browser: Debian's headless Chromium through chromedriver and selenium.
The page loads from a file with no console errors, every plot has its traces, a zoom through
Plotly's API changes the x-range, and a screenshot is not blank. Skipped, with a message, where
Chromium, chromedriver or python3-selenium is absent (tools/setup-debian.sh installs them)."""
import os
import re
import shutil

import numpy as np
import pytest

from conftest import cli

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"


def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.options import Options
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("python3-selenium is not installed (apt-get install python3-selenium): the report's browser test is skipped")
    if not (os.path.exists(CHROMIUM) and os.path.exists(CHROMEDRIVER)):
        pytest.skip("chromium / chromium-driver are not installed (apt-get install chromium chromium-driver): the report's browser test is skipped")
    o = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1400,1200"):
        o.add_argument(a)
    o.binary_location = CHROMIUM
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=o)


@pytest.fixture(scope="module")
def report(src, tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    cli("simulate", src / "scenarios/thesis-ch6-observer-dual-mode.toml", "--set", "simulation.duration_s=20", "--out", d / "thesis", "--quiet")
    cli("simulate", src / "scenarios/epclutch-predictive-ekf.toml", "--set", "simulation.duration_s=20", "--out", d / "ours", "--quiet")
    r = cli("report", d / "thesis", d / "ours", "--out", d / "report.html", check=False)
    if r.returncode == 2 and "plotly.js" in r.stderr:
        pytest.skip("python3-plotly (plotly.js) is not installed: " + r.stderr.strip())
    assert r.returncode == 0, r.stderr
    return d / "report.html"


def test_the_report_is_one_self_contained_file(report):
    html = report.read_text()
    assert "<script src" not in html and "http://" not in html.split("<script>")[0]  # nothing fetched from elsewhere
    assert "Plotly.newPlot" in html and "plotly.js v" in html
    for table in ('id="metrics"', 'id="differences"'):
        assert table in html
        assert html.index('class="plot"') < html.index(table), "the plots come before the tables"
    # the metrics in engineering units: a position error in mm, a pressure error in kPa
    assert re.search(r"<td>mean_abs_position_error_m</td><td>[0-9.]+ mm</td>", html), "position error in mm"
    assert re.search(r"<td>mean_abs_pressure_error_pa</td><td>[0-9.]+ kPa</td>", html), "pressure error in kPa"
    # the title names both runs and the headline metrics
    assert re.search(r"<b>thesis</b>.*mean \|e\| [0-9.]+ mm", html) and re.search(r"<b>ours</b>.*floor ratio", html)
    # 20 s at 1 ms is 20 001 samples a series: drawn as envelopes of at most 6000 points
    n = [len(m.split(",")) for m in re.findall(r'"mode":"lines","name":"(?![^"]*(?:of the plant|steps meeting|steps failing))[^"]*","x":\[([^\]]*)\]', html)]
    assert n and max(n) <= 6000 and min(n) > 10
    # the truth beside the estimates: the plant's theta and D, where the run has them
    for truth in ("thesis: theta_1 of the plant", "thesis: theta_2 of the plant", "thesis: D of the plant (right axis)"):
        assert truth in html, truth


def test_the_report_in_headless_chromium(report, tmp_path):
    d = browser()
    try:
        d.get(report.as_uri())
        plots = d.execute_script("return Array.from(document.querySelectorAll('.js-plotly-plot')).map(e => [e.id, e.data.length])")
        ids = {i: n for i, n in plots}
        for i in ("position", "pressure", "valves", "mode", "estimates", "load"):
            assert ids.get(i, 0) >= 2, f"plot {i} has no traces: {plots}"
        errors = [e for e in d.get_log("browser") if e["level"] == "SEVERE"]
        assert not errors, errors
        before = d.execute_script("return document.getElementById('position').layout.xaxis.range")
        after = d.execute_script("const el = document.getElementById('position');"
                                 "return Plotly.relayout(el, {'xaxis.range': [2, 3]}).then(() => el.layout.xaxis.range)")
        assert after == [2, 3] and before != after
        shot = tmp_path / "report.png"
        d.save_screenshot(str(shot))
    finally:
        d.quit()
    import matplotlib.image
    img = matplotlib.image.imread(str(shot))[..., :3]
    colours = np.unique((img.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    ink = np.mean(img.sum(axis=2) < 2.9)  # not white
    assert len(colours) > 20 and ink > 0.01, f"blank screenshot: {len(colours)} colours, {ink:.3%} ink"


ZOOM = """
const done = arguments[arguments.length - 1];
const el = document.getElementById('position');
const count = (a, b) => { const tr = el.data.find(t => t.name === 'thesis: y'); const i = tr.x.map((x, k) => [x, tr.y[k]]).filter(p => p[0] >= a && p[0] <= b); return i; };
const inView = count(5.0, 5.05).length, whole = el.data.find(t => t.name === 'thesis: y').x.length;
const step = (change, then) => { const before = window.epclutchRedraws || 0; Plotly.relayout(el, change);
  const wait = () => (window.epclutchRedraws || 0) > before ? then() : setTimeout(wait, 20); wait(); };
step({'xaxis.range': [5.0, 5.05]}, () => { const zoomed = count(5.0, 5.05);
  step({'xaxis.autorange': true}, () => done([inView, zoomed, whole, el.data.find(t => t.name === 'thesis: y').x.length,
                                              performance.getEntriesByType('resource').map(e => e.name)])); });
"""


def test_a_zoom_is_redrawn_from_every_sample_in_view(report):
    d = browser()
    try:
        d.get(report.as_uri())
        d.set_script_timeout(30)
        before, zoomed, whole, reset, fetched = d.execute_async_script(ZOOM)
        errors = [e for e in d.get_log("browser") if e["level"] == "SEVERE"]
    finally:
        d.quit()
    assert not errors, errors
    assert not fetched, f"the page fetched {fetched}"
    # 50 ms of a 1 ms trace: the envelope of the whole run has a few points there, the zoom all 51
    assert before < 45 <= len(zoomed), (before, len(zoomed))
    # the samples are the trace's (float32 in the page)
    import csv
    with open(report.parent / "thesis" / "trace.csv") as f:
        rows = [(float(r["t_s"]), float(r["y_m"])) for r in csv.DictReader(f) if 5.0 <= float(r["t_s"]) <= 5.05]
    assert len(zoomed) == len(rows)
    for (t, y), (tz, yz) in zip(rows, zoomed):
        assert abs(tz - t) < 1e-9 and abs(yz - 1e3 * y) <= 1e-6 * max(1.0, abs(1e3 * y)), (t, y, tz, yz)
    # a reset draws the whole run's envelope again
    assert reset == whole


def test_compare_and_report_from_python(report, tmp_path):
    import epclutch
    d = report.parent
    c = epclutch.compare(d / "thesis", d / "ours")
    assert [r["folder"] for r in c["runs"]] == [str(d / "thesis"), str(d / "ours")]
    assert any(x["key"] == "controller.kind" for x in c["scenario_differences"])
    row = next(r for r in c["metrics"] if r["metric"] == "floor_ratio")
    assert row["values"][0] > 1.0 and row["values"][1] > 1.0
    assert "scenario differences" in c["text"]
    out = epclutch.report([d / "ours"], tmp_path / "one.html")
    assert "Plotly.newPlot" in open(out).read()
    with pytest.raises(epclutch.InputError, match="exists"):
        epclutch.report([d / "ours"], tmp_path / "one.html")


def test_the_report_shows_each_steps_verdict(report):
    import csv
    html = report.read_text()
    d = report.parent
    with open(d / "thesis" / "steps.csv") as f:
        rows = list(csv.DictReader(f))
    judged = [r for r in rows if r["judged"] == "1"]
    failed = [r for r in judged if r["meets"] == "0"]
    assert failed, "the thesis's design fails some steps: the test needs them"
    met = len(judged) - len(failed)
    assert f"<b>thesis</b>: {met} of {len(judged)} judged steps meet the requirement" in html
    # the failed steps as crosses on the position plot, each with the criterion it missed
    m = re.search(r'"name":"thesis: step fails","x":\[([^\]]*)\],"y":\[[^\]]*\],"text":\[([^\]]*)\]', html)
    assert m, "no markers of the failed steps"
    assert len(m.group(1).split(",")) == len(failed)
    assert all(t.strip('"').split(":")[0] in ("reach", "steady-state", "overshoot", "openings", "pressure") for t in m.group(2).split('","'))


def test_a_campaign_folders_report_shows_what_drives_its_runs(src, tmp_path):
    (tmp_path / "fleet.toml").write_text(
        f'base = "{src / "scenarios/thesis-ch4-pd-pwm.toml"}"\nruns = 24\nseed = 3\n[vary]\n'
        '"plant.supply_pressure_pa" = { dist = "uniform", low = 6e5, high = 9.5e5 }\n'
        '"plant.coulomb_friction_n" = { dist = "uniform", low = 30.0, high = 32.0 }\n'
        '[[compare]]\nname = "pd"\nset = ["simulation.duration_s=1.0"]\n')
    cli("campaign", tmp_path / "fleet.toml", "--quiet", "--out", tmp_path / "c")
    r = cli("report", tmp_path / "c", "--out", tmp_path / "c.html", check=False)
    if r.returncode == 2 and "plotly.js" in r.stderr:
        pytest.skip("python3-plotly (plotly.js) is not installed: " + r.stderr.strip())
    assert r.returncode == 0, r.stderr
    html = (tmp_path / "c.html").read_text()
    assert 'id="configurations"' in html and "Worst runs of pd" in html and "What they have in common" in html
    for plot in ("dist-floor_ratio", "tornado-pd", "scatter-pd-0"):
        assert f'id="{plot}"' in html, plot
    # the tornado ranks the supply pressure (varied strongly) above the friction (barely)
    tornado = re.search(r'"tornado-pd":\{"data":\[\{"type":"bar","orientation":"h","x":\[([^\]]*)\],"y":\[([^\]]*)\]', html)
    keys = [k.strip('"') for k in tornado.group(2).split(",")]
    assert keys[-1] == "plant.supply_pressure_pa", keys  # the strongest on top: the last bar
    # a campaign folder is reported alone
    r = cli("report", tmp_path / "c", tmp_path / "c", "--out", tmp_path / "two.html", check=False)
    assert r.returncode == 2 and "is a campaign folder: report it alone" in r.stderr


def test_the_steps_are_overlaid_from_their_start_against_the_requirement(report):
    import csv
    import json as json_
    html = report.read_text()
    figures = json_.loads(re.search(r"const EPCLUTCH_FIGURES = (\{.*\});\n", html).group(1).replace("<\\/", "</"))
    steps = figures["steps"]
    with open(report.parent / "thesis" / "steps.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["judged"] == "1"]
    met = [r for r in rows if r["meets"] == "1"]
    failed = [r for r in rows if r["meets"] == "0"]
    by = {t["name"]: t for t in steps["data"]}
    good, bad = by[f"thesis: {len(met)} steps meeting"], by[f"thesis: {len(failed)} steps failing"]
    assert good["line"]["color"] == "#2ca02c" and bad["line"]["color"] == "#d62728"
    # each step apart (a gap), from 0 ms, the distance to its target along the step: the trace's
    # position at the step's start and 100 ms later (to 0.1 um)
    with open(report.parent / "thesis" / "trace.csv") as f:
        y = {round(float(r["t_s"]), 6): float(r["y_m"]) for r in csv.DictReader(f)}
    for trace, chosen in ((good, met), (bad, failed)):
        starts = [0] + [i + 1 for i, x in enumerate(trace["x"]) if x is None][:-1]
        assert len(starts) == len(chosen)
        for at, r in zip(starts, chosen):
            t0, to, sign = float(r["t_start_s"]), float(r["to_m"]), 1.0 if float(r["to_m"]) >= float(r["from_m"]) else -1.0
            for k in (0, 100):
                assert trace["x"][at + k] == float(k)
                assert abs(trace["y"][at + k] - 1e3 * sign * (y[round(t0 + 1e-3 * k, 6)] - to)) < 1e-4, (r, k)
            assert trace["y"][at] < 0.0  # every step starts short of its target
    # the requirement's reach time marked
    assert steps["layout"]["annotations"][0]["text"] == "required reach 100 ms"


def test_two_threads_reporting_to_one_file_each_leave_a_whole_page(report, tmp_path):
    import concurrent.futures
    import epclutch
    d = report.parent
    out = tmp_path / "same.html"
    pages = {}
    for name in ("thesis", "ours"):
        epclutch.report([d / name], tmp_path / f"{name}.html")
        pages[name] = (tmp_path / f"{name}.html").read_bytes()
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for _ in range(6):
            a = pool.submit(epclutch.report, [d / "thesis"], out, force=True)
            b = pool.submit(epclutch.report, [d / "ours"], out, force=True)
            a.result(), b.result()  # neither fails
            assert out.read_bytes() in pages.values(), "a page mixed from two reports"
    assert not [p for p in os.listdir(tmp_path) if ".tmp." in p], os.listdir(tmp_path)


def test_hostile_run_names_are_text_fetch_nothing_and_hide_no_plot(report, tmp_path):
    # a folder name that opened an HTML comment inside the script (every plot blank), and one of
    # Plotly's pseudo-HTML whose style fetched a URL from the "offline" page
    import http.server
    import threading
    hits = []

    class Count(http.server.BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802
            hits.append(self.path)
            self.send_response(204)
            self.end_headers()

        def log_message(self, *args):
            pass

    server = http.server.HTTPServer(("127.0.0.1", 0), Count)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    port = server.server_address[1]
    names = ["b<!--<script>", f'<span style="background:url(http:127.0.0.1:{port}?x)">s', "<b>bold</b>".replace("/", "")]
    for n in names:
        shutil.copytree(report.parent / "thesis", tmp_path / n)
    out = tmp_path / "hostile.html"
    cli("report", *[tmp_path / n for n in names], "--out", out)
    d = browser()
    try:
        d.get(out.as_uri())
        d.set_script_timeout(20)
        plots = d.execute_async_script("const done = arguments[arguments.length - 1]; setTimeout(() => done("
                                       "Array.from(document.querySelectorAll('div.plot[id]')).map(e => [e.id, e.data ? e.data.length : 0])), 1500);")
        legend = d.execute_script("return Array.from(document.querySelectorAll('#position .legendtext')).map(e => e.textContent)")
        errors = [e for e in d.get_log("browser") if e["level"] == "SEVERE"]
    finally:
        d.quit()
        server.shutdown()
    assert plots and all(n > 0 for _, n in plots), f"a plot hidden: {plots}"
    assert not errors, errors
    assert not hits, f"the page fetched {hits}"
    # the names shown as they are, markup and all
    for n in names:
        assert any(t.startswith(n + ":") for t in legend), (n, legend[:6])
