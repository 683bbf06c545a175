"""Screenshot of the web console after some prompts, for the README: drives headless Chromium over
the DevTools protocol (needs the `websockets` package, e.g. the test venv .deps/openpi-venv).
Usage: console_screenshot.py URL OUT.png PROMPT [PROMPT ...] against `tacstyle serve --ui`
(window 1280x820; WINDOW=WxH for another)."""
import json, subprocess, sys, tempfile, time, os, base64
from websockets.sync.client import connect
url, out, prompts = sys.argv[1], sys.argv[2], sys.argv[3:]
prof = tempfile.mkdtemp()
p = subprocess.Popen(["/usr/bin/chromium","--headless","--no-sandbox","--disable-gpu","--disable-dev-shm-usage","--disable-background-networking","--no-first-run","--window-size=" + os.environ.get("WINDOW", "1280x820").replace("x", ","),"--remote-debugging-port=0",f"--user-data-dir={prof}","about:blank"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
f = os.path.join(prof, "DevToolsActivePort")
while not (os.path.exists(f) and len(open(f).read().split()) >= 2): time.sleep(0.1)
port, path = open(f).read().split()[:2]
ws = connect(f"ws://127.0.0.1:{port}{path}", max_size=None)  # closed with the browser
n = [0]
def call(method, params={}, sid=None):
    n[0] += 1; m = {"id": n[0], "method": method, "params": params}
    if sid: m["sessionId"] = sid
    ws.send(json.dumps(m))
    while True:
        r = json.loads(ws.recv())
        if r.get("id") == n[0]: return r.get("result", {})
t = call("Target.createTarget", {"url": "about:blank"})["targetId"]
sid = call("Target.attachToTarget", {"targetId": t, "flatten": True})["sessionId"]
call("Page.enable", {}, sid); call("Page.navigate", {"url": url}, sid)
ev = lambda e: call("Runtime.evaluate", {"expression": e, "returnByValue": True}, sid).get("result", {}).get("value")
while ev("document.getElementById('status')?.dataset.ready === '1'") is not True: time.sleep(0.1)
for i, pr in enumerate(prompts):
    ev(f"(() => {{ document.getElementById('prompt').value = {json.dumps(pr)}; document.getElementById('send').click(); return true; }})()")
    while ev(f"document.querySelectorAll('#turns .turn[data-done=\"1\"]').length === {i+1}") is not True: time.sleep(0.1)
time.sleep(6)
open(out, "wb").write(base64.b64decode(call("Page.captureScreenshot", {"format": "png"}, sid)["data"]))
p.kill()
