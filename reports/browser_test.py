#!/usr/bin/env python3
"""Browser test of a report's index.html in headless Chromium.

    browser_test.py REPORT_DIR WORK_DIR [--chromium PATH]

Loads REPORT_DIR/index.html with --dump-dom (console messages logged to
stderr via --enable-logging=stderr --v=0) and asserts: the tables are there
(cross-library, per class, findings, seed claims, budgets, coverage,
metadata), every plot that reports/plot.py plans for this results.json is a
<figure class="plot"> holding an SVG, the page's own script ran and counted
them, the page references nothing on the network, and there were no console
messages at all (the page logs nothing, so any message is an error, a CSP
violation or a failed load). Saves WORK_DIR/screenshot.png. First proves the
console detector on a page that logs an error, so a Chromium that stopped
reporting console messages fails the test instead of passing it blindly.
"""
import html.parser
import json
import os
import subprocess
import sys
import tempfile

FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]


def chromium(binary, work, url, *extra):
    profile = tempfile.mkdtemp(prefix="profile-", dir=work)  # a new empty profile every run
    cmd = [binary, *FLAGS, f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", *extra, url]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=90)
    return p.returncode, p.stdout, p.stderr


def console_lines(stderr):
    return [l for l in stderr.splitlines() if ":CONSOLE" in l]


class Dom(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.body, self.figs, self.stack, self.net = set(), {}, [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "body":
            self.body = a
        for k in ("src", "href"):
            v = a.get(k) or ""
            if v.startswith(("http:", "https:", "//")) and tag not in ("svg",):
                self.net.append(f"<{tag} {k}={v}>")
        if tag == "figure" and "plot" in (a.get("class") or "").split():
            self.figs.append({"id": a.get("id"), "svg": False})
            self.stack.append(len(self.figs) - 1)
        elif tag == "svg" and self.stack:
            self.figs[self.stack[-1]]["svg"] = True

    def handle_endtag(self, tag):
        if tag == "figure" and self.stack:
            self.stack.pop()


def main():
    report, work = sys.argv[1], sys.argv[2]
    binary = "chromium"
    if "--chromium" in sys.argv:
        binary = sys.argv[sys.argv.index("--chromium") + 1]
    os.makedirs(work, exist_ok=True)
    failures = []

    # 0. The detector itself.
    probe = os.path.join(work, "probe.html")
    with open(probe, "w") as f:
        f.write('<!DOCTYPE html><html><body><script>console.error("qc-probe-error")</script></body></html>')
    _, _, err = chromium(binary, work, "file://" + probe, "--dump-dom")
    if not any("qc-probe-error" in l for l in console_lines(err)):
        print("FAIL: Chromium did not report a console.error of the probe page; cannot check console errors", file=sys.stderr)
        print(err[-2000:], file=sys.stderr)
        return 1

    # 1. The report.
    index = os.path.abspath(os.path.join(report, "index.html"))
    rc, dom_text, err = chromium(binary, work, "file://" + index, "--dump-dom")
    if rc != 0:
        failures.append(f"chromium --dump-dom exited {rc}")
    with open(os.path.join(work, "dom.html"), "w") as f:
        f.write(dom_text)
    dom = Dom()
    dom.feed(dom_text)

    for need in ("main", "main-table-table", "classes", "findings", "worst-inputs", "seed-claims", "gate", "coverage",
                 "metadata", "metadata-table", "plots", "statuses-table"):
        if need not in dom.ids:
            failures.append(f"missing element #{need}")
    if not any(i.startswith("class-") for i in dom.ids):
        failures.append("no per-class table")

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import plot  # the same planner that made the page

    with open(os.path.join(report, "results.json")) as f:
        planned = [p[0] for p in plot.plan(json.load(f))]
    got = [f["id"] for f in dom.figs]
    if got != planned:
        failures.append(f"plots on the page {got} != planned {planned}")
    empty = [f["id"] for f in dom.figs if not f["svg"]]
    if empty:
        failures.append(f"figures without an SVG: {empty}")
    if not planned:
        failures.append("no plots planned (test report too small?)")
    if dom.body.get("data-plot-count") != str(len(planned)):
        failures.append(f"data-plot-count {dom.body.get('data-plot-count')} != {len(planned)}")
    if dom.body.get("data-plots-rendered") != str(len(planned)):
        failures.append(f"the page's script counted {dom.body.get('data-plots-rendered')} rendered plots, expected {len(planned)}")
    if dom.net:
        failures.append(f"network references: {dom.net[:5]}")
    msgs = console_lines(err)
    if msgs:
        failures.append("console messages: " + " | ".join(msgs[:5]))

    # 2. Screenshot.
    shot = os.path.join(work, "screenshot.png")
    if os.path.exists(shot):
        os.remove(shot)
    chromium(binary, work, "file://" + index, f"--screenshot={shot}", "--window-size=1400,2400", "--hide-scrollbars")
    if not os.path.exists(shot) or os.path.getsize(shot) < 1000:
        failures.append("no screenshot written")

    for f in failures:
        print("FAIL:", f, file=sys.stderr)
    if not failures:
        print(f"browser test passed: {len(planned)} plots, tables present, no console messages; screenshot {shot}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
