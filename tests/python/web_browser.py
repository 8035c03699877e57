"""Helpers for the web viewer's browser tests: a static file server on 127.0.0.1 (an ephemeral
port, stopped by the caller) and headless Chromium with software WebGL2, driven by selenium."""

import functools
import http.server
import io
import threading

import numpy as np
from PIL import Image


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


class StaticServer:
    """Serves `directory` on 127.0.0.1 from a thread; `url` ends with a slash."""

    def __init__(self, directory):
        handler = functools.partial(QuietHandler, directory=str(directory))
        self.httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/"
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def stop(self):
        self.httpd.shutdown()
        self.httpd.server_close()
        self.thread.join(timeout=10)


def chromium(width=900, height=560):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
                 "--no-sandbox", "--disable-dev-shm-usage", f"--window-size={width},{height}",
                 "--force-device-scale-factor=1", "--disable-gpu-driver-bug-workarounds"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def wait_ready(driver, timeout=60):
    """Waits for window.plenillum.ready; returns its value, or {"error": message} if it failed."""
    driver.set_script_timeout(timeout)
    return driver.execute_async_script(
        "const done = arguments[arguments.length - 1];"
        "const wait = () => window.plenillum && window.plenillum.ready ?"
        "  window.plenillum.ready.then(done, (e) => done({error: e.message})) : setTimeout(wait, 20);"
        "wait();")


def call_api(driver, body, *args):
    """Runs `body` (JS, may await, `args` bound to arguments) and returns its value, or
    {"error": message} when it throws."""
    return driver.execute_async_script(
        "const done = arguments[arguments.length - 1];"
        f"(async (...args) => {{ {body} }})(...Array.from(arguments).slice(0, -1))"
        ".then(done, (e) => done({error: e.message}));", *args)


def canvas_pixels(driver):
    """The view canvas as the screen shows it: an element screenshot, (H, W, 3) uint8."""
    canvas = driver.find_element("id", "view")
    image = Image.open(io.BytesIO(canvas.screenshot_as_png)).convert("RGB")
    return np.asarray(image)
