"""The README's screenshot of the live page (``docs/live_view.png``), taken as a user sees it.

    python tools/live_screenshot.py [--config configs/paper_rendered.yaml] [--at 62]
                                    [--out docs/live_view.png]

Runs ``quadtrack run CONFIG --live 0`` (into a temporary folder), opens the page in headless
Chromium (Debian's package, through playwright: ``tests/live_helpers.py``), waits until the
run is in track past ``--at`` simulated seconds, pauses it (the page is still), takes the
screenshot, resumes and lets the run end.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.live_helpers import Browser, Served  # noqa: E402

WAIT = 600_000  # [ms] the bound of each wait on the page


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="configs/paper_rendered.yaml")
    parser.add_argument(
        "--at", type=float, default=62.0, help="simulated time [s] to pause at (the lock: 57.6 s)"
    )
    parser.add_argument("--out", default=str(ROOT / "docs" / "live_view.png"))
    args = parser.parse_args()
    browser = Browser(size=(1400, 1000))
    with tempfile.TemporaryDirectory() as folder:
        served = Served("run", args.config, "--stop", str(args.at + 3.0), "--out",
                        str(Path(folder) / "run"), "--live", "0", "--realtime", "1",
                        "--quiet")  # fmt: skip
        try:
            page = browser.page(served.url)
            page.wait_for_function(
                f"document.getElementById('phase').textContent === 'track' && "
                f"parseFloat(document.getElementById('time').textContent) > {args.at}",
                timeout=WAIT,
            )
            page.click("#pause")
            page.wait_for_function("document.getElementById('state').textContent === 'paused'",
                                   timeout=WAIT)  # fmt: skip
            page.screenshot(path=args.out, full_page=True)
            page.click("#pause")
            status, _out, err = served.wait()
            if status != 0:
                print(err[-2000:], file=sys.stderr)
                return status
        finally:
            served.kill()
            browser.close()
    print(f"written {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
