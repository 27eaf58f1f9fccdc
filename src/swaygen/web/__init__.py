"""A browser example that draws any variant from `manifest.json` alone (WebGL2 and WebGPU):
`manifest_driver.js` (the driver), `manifest_fields.js` (running a variant's fields, loaded after
it) and `manifest_driver.html` (a page using them). Copy both next
to a build's out/ folder; `tests/test_manifest_driven_page.py` runs them in headless Chromium."""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent
DRIVER_JS = HERE / "manifest_driver.js"
DRIVER_PAGE = HERE / "manifest_driver.html"
FIELDS_JS = HERE / "manifest_fields.js"
