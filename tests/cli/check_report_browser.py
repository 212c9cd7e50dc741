#!/usr/bin/python3
"""The pipeline's report.html as a reader sees it: rendered by headless Chromium at 1280 px.

usage: check_report_browser.py DIR [--chromium PATH] [--screenshot OUT.png]

Loads a copy of DIR/report.html with a probe script (first in <head>: records console.error calls,
uncaught errors and resources that fail to load; after the load event: every image's decoded size,
the page's scroll width and height, the text length) through `chromium --headless --dump-dom`, then
screenshots the unmodified report at 1280 x its height (DIR/report_screenshot.png unless
--screenshot). Fails on: an image that did not decode, Fig 1 (the filling) not in the first 900 px, a console error, horizontal scrolling
(scroll width > 1280), a page with no text or no height, a screenshot of one colour.
Exits 77 (ctest SKIP_RETURN_CODE) with a message when Chromium is not installed.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

WIDTH = 1280

PROBE_HEAD = """<script>
window.__janssen_errors = [];
(function () {
  var orig = console.error;
  console.error = function () {
    window.__janssen_errors.push('console.error: ' + Array.prototype.join.call(arguments, ' '));
    return orig.apply(console, arguments);
  };
  window.addEventListener('error', function (e) {
    var t = e.target;
    if (t && t !== window && (t.src || t.href)) window.__janssen_errors.push('failed to load: ' + (t.src || t.href).slice(0, 80));
    else window.__janssen_errors.push('uncaught: ' + e.message);
  }, true);
})();
</script>"""

PROBE_TAIL = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.map.call(document.images, function (i) {
    return {alt: i.alt.slice(0, 60), complete: i.complete, w: i.naturalWidth, h: i.naturalHeight,
            shown_w: i.getBoundingClientRect().width, shown_h: i.getBoundingClientRect().height,
            top: i.getBoundingClientRect().top + window.scrollY};
  });
  var r = document.createElement('pre');
  r.id = 'janssen-probe';
  r.textContent = 'JANSSEN_PROBE' + JSON.stringify({
    errors: window.__janssen_errors, images: imgs,
    scroll_width: document.documentElement.scrollWidth, inner_width: window.innerWidth,
    height: document.documentElement.scrollHeight, text: (document.body.innerText || '').length}) + 'JANSSEN_PROBE';
  document.body.appendChild(r);
});
</script>"""


def chromium_command(exe, profile):
    return [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--enable-logging=stderr",
            "--log-level=0", "--user-data-dir=" + profile, "--virtual-time-budget=10000"]


def main():
    args = sys.argv[1:]
    d = args[0]
    exe = None
    shot = os.path.join(d, "report_screenshot.png")
    if "--chromium" in args:
        exe = args[args.index("--chromium") + 1]
    if "--screenshot" in args:
        shot = args[args.index("--screenshot") + 1]
    exe = exe or shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        print("check_report_browser: SKIPPED: Chromium is not installed (Debian package chromium; "
              "./run.sh validate installs it)")
        return 77
    report = os.path.join(d, "report.html")
    if not os.path.isfile(report):
        print("check_report_browser: FAILED: no " + report)
        return 1
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        page = open(report, encoding="utf-8").read()
        if "<head>" not in page or "</body>" not in page:
            print("check_report_browser: FAILED: report.html has no <head> or </body>")
            return 1
        probe = page.replace("<head>", "<head>" + PROBE_HEAD, 1).replace("</body>", PROBE_TAIL + "</body>", 1)
        probe_path = os.path.join(tmp, "probe.html")
        with open(probe_path, "w", encoding="utf-8") as f:
            f.write(probe)
        cmd = chromium_command(exe, os.path.join(tmp, "profile")) + ["--window-size=%d,900" % WIDTH, "--dump-dom",
                                                                     "file://" + probe_path]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
        m = re.search(r"<pre id=\"janssen-probe\">JANSSEN_PROBE(.*?)JANSSEN_PROBE</pre>", r.stdout, re.S)
        if not m:
            print("check_report_browser: FAILED: the probe did not report (chromium exit %d)\n%s" %
                  (r.returncode, r.stderr[-2000:]))
            return 1
        import html as _html
        info = json.loads(_html.unescape(m.group(1)))
        for e in info["errors"]:
            failures.append("console error: " + e)
        for line in r.stderr.splitlines():  # console messages the probe cannot see (e.g. CSP, parse errors)
            if ":CONSOLE" in line and re.search(r"Uncaught|Failed to load|Refused|Error", line):
                failures.append("console: " + line.split("]", 1)[-1].strip()[:200])
        if not info["images"]:
            failures.append("no images in the report")
        for img in info["images"]:
            if not img["complete"] or img["w"] == 0 or img["h"] == 0:
                failures.append("image did not decode: " + img["alt"])
            elif img["shown_w"] < 50 or img["shown_h"] < 50:
                failures.append("image drawn smaller than 50 px: %s (%.0f x %.0f)" % (img["alt"], img["shown_w"], img["shown_h"]))
        fig1 = [i for i in info["images"] if i["alt"].startswith("Fig 1")]
        if fig1 and fig1[0]["top"] > 900:  # the filling beside the tables, not below them
            failures.append("Fig 1 starts %.0f px down the page: expected it in the first screen (900 px)" % fig1[0]["top"])
        if info["scroll_width"] > info["inner_width"]:
            failures.append("horizontal scroll at %d px: the page is %d px wide" % (info["inner_width"], info["scroll_width"]))
        if info["text"] < 200 or info["height"] < 200:
            failures.append("blank page: %d characters of text, %d px high" % (info["text"], info["height"]))

        height = max(900, min(int(info["height"]), 16000))
        cmd = chromium_command(exe, os.path.join(tmp, "profile2")) + ["--window-size=%d,%d" % (WIDTH, height),
                                                                      "--screenshot=" + os.path.abspath(shot),
                                                                      "file://" + os.path.abspath(report)]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
        if not os.path.isfile(shot) or os.path.getsize(shot) == 0:
            failures.append("no screenshot (chromium exit %d): %s" % (r.returncode, r.stderr[-500:]))
        else:
            try:
                from PIL import Image
                with Image.open(shot) as im:
                    extrema = im.convert("RGB").getextrema()
                    if all(lo == hi for lo, hi in extrema):
                        failures.append("the screenshot is a single colour (blank page)")
                    size = im.size
            except ImportError:
                size = ("?", "?")
    print("check_report_browser: %d images, page %d x %d px, %d characters; screenshot %s (%s x %s)" %
          (len(info["images"]), info["scroll_width"], info["height"], info["text"], shot, size[0], size[1]))
    if failures:
        print("check_report_browser: FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("check_report_browser: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
