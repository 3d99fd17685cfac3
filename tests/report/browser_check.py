#!/usr/bin/env python3
"""Opens a uamp report page in headless Chromium over the DevTools protocol (standard library only)
with the network off, and prints one JSON object of measurements to stdout:

  console_errors     console.error calls, uncaught exceptions and error log entries
  requests           URLs the page asked for other than the page itself (file:, data:, blob: excluded)
  ready_ms           performance.now() when the page declared itself interactive (window.uampReport.readyMs)
  wall_ready_ms      wall time from the navigation command to that point, as seen from this script
  regions            per named region (the 3-D view, each plot): its rectangle and the share of its
                     pixels that differ from the region's dominant (background) colour, in a screenshot
  scrub              3-D view pixels before/after dragging the scrubber from 20 % to 80 %: share of
                     pixels that changed, and the time shown before and after
  webgl              whether the 3-D view got a WebGL context

Usage: browser_check.py PAGE.html [--screenshot OUT.png] [--chromium PATH] [--size WxH]
"""
import argparse, base64, json, os, shutil, socket, struct, subprocess, sys, tempfile, time, zlib
import urllib.parse


# ------------------------------------------------------------------ minimal WebSocket client (RFC 6455)
class WebSocket:
    def __init__(self, url, timeout=60):
        u = urllib.parse.urlparse(url)
        self.sock = socket.create_connection((u.hostname, u.port), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        req = (f"GET {u.path} HTTP/1.1\r\nHost: {u.hostname}:{u.port}\r\nUpgrade: websocket\r\n"
               f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n")
        self.sock.sendall(req.encode())
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise RuntimeError("websocket handshake: connection closed")
            head += chunk
        if b" 101 " not in head.split(b"\r\n")[0]:
            raise RuntimeError("websocket handshake failed: " + head.decode(errors="replace"))
        self.buf = head.split(b"\r\n\r\n", 1)[1]

    def send(self, text):
        data = text.encode()
        header = bytearray([0x81])
        n = len(data)
        if n < 126:
            header.append(0x80 | n)
        elif n < 65536:
            header.append(0x80 | 126); header += struct.pack(">H", n)
        else:
            header.append(0x80 | 127); header += struct.pack(">Q", n)
        mask = os.urandom(4)
        header += mask
        self.sock.sendall(bytes(header) + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def _read(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(1 << 20)
            if not chunk:
                raise RuntimeError("websocket closed")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def recv(self):
        message = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            payload = self._read(n)
            opcode = b0 & 0x0F
            if opcode == 8:
                raise RuntimeError("websocket closed by the browser")
            if opcode in (9, 10):
                continue
            message += payload
            if b0 & 0x80:
                return message.decode()


class Cdp:
    def __init__(self, ws):
        self.ws, self.next_id, self.events = ws, 1, []

    def call(self, method, params=None, session=None, timeout=60):
        i = self.next_id
        self.next_id += 1
        msg = {"id": i, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.ws.send(json.dumps(msg))
        deadline = time.time() + timeout
        while time.time() < deadline:
            m = json.loads(self.ws.recv())
            if m.get("id") == i:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)
        raise RuntimeError(f"{method}: no answer within {timeout} s")

    def wait_event(self, name, timeout=60):
        deadline = time.time() + timeout
        for m in self.events:
            if m.get("method") == name:
                return m
        while time.time() < deadline:
            m = json.loads(self.ws.recv())
            self.events.append(m)
            if m.get("method") == name:
                return m
        raise RuntimeError(f"no {name} within {timeout} s")


# ------------------------------------------------------------------ PNG decoding (8-bit RGB/RGBA only)
def decode_png(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            width, height, depth, color = struct.unpack(">IIBB", body[:10])
            if depth != 8 or color not in (2, 6):
                raise RuntimeError(f"unsupported PNG (depth {depth}, colour type {color})")
            bpp = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:
            for x in range(bpp, stride):
                line[x] = (line[x] + line[x - bpp]) & 0xFF
        elif f == 2:
            for x in range(stride):
                line[x] = (line[x] + prev[x]) & 0xFF
        elif f == 3:
            for x in range(stride):
                left = line[x - bpp] if x >= bpp else 0
                line[x] = (line[x] + ((left + prev[x]) >> 1)) & 0xFF
        elif f == 4:
            for x in range(stride):
                a = line[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 0xFF
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def region_pixels(img, rect):
    width, height, bpp, rows = img
    x0, y0 = max(0, int(rect["x"])), max(0, int(rect["y"]))
    x1, y1 = min(width, int(rect["x"] + rect["w"])), min(height, int(rect["y"] + rect["h"]))
    return [tuple(rows[y][x * bpp:x * bpp + 3]) for y in range(y0, y1) for x in range(x0, x1)]


def drawn_share(pixels):
    """Share of pixels that differ (by more than a small tolerance) from the most common colour."""
    if not pixels:
        return 0.0
    counts = {}
    for p in pixels:
        counts[p] = counts.get(p, 0) + 1
    bg = max(counts, key=counts.get)
    differ = sum(1 for p in pixels if max(abs(p[0] - bg[0]), abs(p[1] - bg[1]), abs(p[2] - bg[2])) > 8)
    return differ / len(pixels)


def coloured_share(pixels):
    """Share of saturated pixels (curves are drawn in colour; grid, axes and text are grey)."""
    if not pixels:
        return 0.0
    return sum(1 for p in pixels if max(p) - min(p) > 60) / len(pixels)


def changed_share(a, b):
    if not a or len(a) != len(b):
        return 0.0
    return sum(1 for p, q in zip(a, b) if max(abs(p[i] - q[i]) for i in range(3)) > 8) / len(a)


# ------------------------------------------------------------------ the check
def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("page")
    ap.add_argument("--screenshot")
    ap.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    ap.add_argument("--size", default="1400x1000")
    ap.add_argument("--timeout", type=float, default=60)
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    url = "file://" + os.path.abspath(args.page)

    profile = tempfile.mkdtemp(prefix="uamp-chromium-")
    cmd = [args.chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
           "--use-angle=swiftshader", "--remote-debugging-port=0", f"--user-data-dir={profile}",
           "--no-first-run", "--no-default-browser-check", "--disable-extensions",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--host-resolver-rules=MAP * ~NOTFOUND", f"--window-size={w},{h}", "about:blank"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    result = {}
    try:
        ws_url, t0 = None, time.time()
        while time.time() - t0 < args.timeout:
            line = proc.stderr.readline()
            if not line:
                if proc.poll() is not None:
                    raise RuntimeError("chromium exited before listening")
                continue
            if "DevTools listening on" in line:
                ws_url = line.split("DevTools listening on", 1)[1].strip()
                break
        if not ws_url:
            raise RuntimeError("chromium did not report its DevTools endpoint")
        cdp = Cdp(WebSocket(ws_url, timeout=args.timeout))
        target = cdp.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        s = cdp.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            cdp.call(domain + ".enable", session=s)
        cdp.call("Network.emulateNetworkConditions", {"offline": True, "latency": 0, "downloadThroughput": -1,
                                                      "uploadThroughput": -1}, session=s)
        cdp.call("Emulation.setDeviceMetricsOverride", {"width": w, "height": h, "deviceScaleFactor": 1,
                                                        "mobile": False}, session=s)
        cdp.events.clear()
        t_nav = time.time()
        cdp.call("Page.navigate", {"url": url}, session=s)
        cdp.wait_event("Page.loadEventFired", timeout=args.timeout)
        ready = None
        while time.time() - t_nav < args.timeout:
            r = cdp.call("Runtime.evaluate", {"expression": "window.uampReport && window.uampReport.readyMs",
                                              "returnByValue": True}, session=s)
            v = r.get("result", {}).get("value")
            if isinstance(v, (int, float)):
                ready = v
                break
            time.sleep(0.05)
        result["wall_ready_ms"] = (time.time() - t_nav) * 1000.0
        result["ready_ms"] = ready
        result["marks"] = cdp.call("Runtime.evaluate", {"expression": "JSON.stringify(window.uampReport && "
                                   "window.uampReport.marks)", "returnByValue": True}, session=s)["result"].get("value")
        info = cdp.call("Runtime.evaluate", {"expression": "JSON.stringify(window.uampReport ? "
                                             "window.uampReport.layout() : null)", "returnByValue": True},
                        session=s)["result"].get("value")
        layout = json.loads(info) if info else None
        result["layout"] = layout
        result["webgl"] = bool(layout and layout.get("webgl"))
        result["notice"] = cdp.call("Runtime.evaluate", {"expression": "(document.getElementById('notice') || {}).hidden "
                                    "=== false ? document.getElementById('notice').textContent : ''",
                                    "returnByValue": True}, session=s)["result"].get("value")
        if layout and layout.get("height", 0) > h:
            # The whole page in one screenshot: the viewport as tall as the document.
            cdp.call("Emulation.setDeviceMetricsOverride", {"width": w, "height": int(layout["height"]),
                                                            "deviceScaleFactor": 1, "mobile": False}, session=s)
            time.sleep(0.5)
            info = cdp.call("Runtime.evaluate", {"expression": "JSON.stringify(window.uampReport.layout())",
                                                 "returnByValue": True}, session=s)["result"].get("value")
            layout = json.loads(info)
            result["layout"] = layout

        def shot():
            data = base64.b64decode(cdp.call("Page.captureScreenshot", {"format": "png"}, session=s)["data"])
            return data, decode_png(data)

        png, img = shot()
        if args.screenshot:
            with open(args.screenshot, "wb") as f:
                f.write(png)
        result["regions"] = {}
        if layout:
            for name, rect in layout["regions"].items():
                px = region_pixels(img, rect)
                result["regions"][name] = {"rect": rect, "drawn": drawn_share(px), "coloured": coloured_share(px)}

        scrub = {}
        if layout and layout.get("scrubber"):
            sr, view = layout["scrubber"], layout["regions"]["view"]

            def drag_to(frac_from, frac_to):
                y = sr["y"] + sr["h"] / 2
                xa, xb = sr["x"] + frac_from * sr["w"], sr["x"] + frac_to * sr["w"]
                cdp.call("Input.dispatchMouseEvent", {"type": "mousePressed", "x": xa, "y": y, "button": "left",
                                                      "clickCount": 1}, session=s)
                for k in range(1, 6):
                    cdp.call("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": xa + (xb - xa) * k / 5, "y": y,
                                                          "button": "left", "buttons": 1}, session=s)
                cdp.call("Input.dispatchMouseEvent", {"type": "mouseReleased", "x": xb, "y": y, "button": "left",
                                                      "clickCount": 1}, session=s)
                time.sleep(0.3)

            def shown_time():
                return cdp.call("Runtime.evaluate", {"expression": "window.uampReport.time()",
                                                     "returnByValue": True}, session=s)["result"].get("value")

            drag_to(0.5, 0.2)
            _, a = shot()
            scrub["time_a"] = shown_time()
            drag_to(0.2, 0.8)
            _, b = shot()
            scrub["time_b"] = shown_time()
            scrub["changed"] = changed_share(region_pixels(a, view), region_pixels(b, view))
        result["scrub"] = scrub

        errors, requests = [], []
        for m in cdp.events:
            method, p = m.get("method"), m.get("params", {})
            if method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                errors.append("console: " + " ".join(str(a.get("value", a.get("description", "")))
                                                     for a in p.get("args", [])))
            elif method == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                errors.append("exception: " + str(d.get("exception", {}).get("description", d.get("text"))))
            elif method == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                errors.append("log: " + p["entry"].get("text", ""))
            elif method == "Network.requestWillBeSent":
                u = p.get("request", {}).get("url", "")
                if u != url and not u.startswith(("data:", "blob:")):
                    requests.append(u)
        result["console_errors"] = errors
        result["requests"] = requests
        try:
            cdp.call("Browser.close", timeout=10)
        except Exception:
            pass
    except Exception as e:  # reported, not raised: the caller asserts on the JSON
        result["failure"] = f"{type(e).__name__}: {e}"
    finally:
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        shutil.rmtree(profile, ignore_errors=True)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
