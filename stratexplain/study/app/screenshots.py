"""``python -m stratexplain.study.app.screenshots --out docs/images``: the guide's screenshots.

Starts the app on a free 127.0.0.1 port against a fresh database in a temporary folder and takes,
in headless Chromium (Debian's ``chromium`` and ``chromedriver``, through selenium, as the
browser tests do), three PNGs: an explanation screen (``study_explanation.png``, landmark images),
the maze game screen a few moves in (``study_game.png``) and the social-navigation game screen
while the arrow keys are held (``study_socialnav_game.png``). The participants are scripted.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from stratexplain.study.app.chromium import headless_chromium, wait_for

__all__ = ["main", "take_screenshots"]


def _save(session, path: Path) -> None:  # noqa: ANN001
    from stratexplain._io import atomic_path

    with atomic_path(path) as tmp:
        Path(tmp).write_bytes(session.get_screenshot_as_png())


def _past_consent(session, url: str, pid: str) -> None:  # noqa: ANN001
    from selenium.webdriver.common.by import By

    session.get(f"{url}/?participant={pid}")
    wait_for(session, "return document.getElementById('agree')")
    session.find_element(By.ID, "agree").click()
    wait_for(session, "return document.getElementById('next')")


def take_screenshots(url: str, out: Path) -> list[Path]:
    """Take the three screenshots from the app at ``url`` into ``out``; return their paths.

    The first participant of the schedule (seed 0) is in a condition of its own; the script
    starts participants until one is in ``landmark_images`` for the explanation screen.
    """
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    out.mkdir(parents=True, exist_ok=True)
    written = []
    session = headless_chromium(1000, 1000, "--hide-scrollbars")
    try:
        for i in range(8):
            pid = f"shot-{i}"
            _past_consent(session, url, pid)
            if (
                session.execute_script("return window.studyApp.screen.condition")
                == "landmark_images"
            ):
                break
        wait_for(
            session, "const i = document.querySelector('#explanation img'); return i && i.complete"
        )
        written.append(out / "study_explanation.png")
        _save(session, written[-1])
        session.find_element(By.ID, "next").click()
        wait_for(session, "return document.getElementById('game')")
        for key in (Keys.ARROW_RIGHT, Keys.ARROW_RIGHT, Keys.ARROW_UP):
            t = session.execute_script("return window.studyApp.view.t")
            ActionChains(session).send_keys(key).perform()
            wait_for(session, f"return window.studyApp.view.t > {t}")
        written.append(out / "study_game.png")
        _save(session, written[-1])
    finally:
        session.quit()
    return written


def take_socialnav_screenshot(url: str, out: Path) -> Path:
    """The social-navigation game screen, agent 1 driven with held keys for about 3 s."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    session = headless_chromium(800, 900, "--hide-scrollbars")
    try:
        _past_consent(session, url, "shot-nav")
        session.find_element(By.ID, "next").click()
        wait_for(session, "return document.getElementById('game')")
        ActionChains(session).key_down(Keys.ARROW_UP).perform()
        wait_for(session, "return window.studyApp.view.t >= 15")
        ActionChains(session).key_up(Keys.ARROW_UP).key_down(Keys.ARROW_LEFT).perform()
        wait_for(session, "return window.studyApp.view.t >= 32")
        path = out / "study_socialnav_game.png"
        _save(session, path)
        ActionChains(session).key_up(Keys.ARROW_LEFT).perform()
        return path
    finally:
        session.quit()


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: ``--out`` folder, ``--media-dir`` (explanations to reuse) and the app's
    explanation options."""
    from stratexplain.study.simulate import start_app, stop_app

    p = argparse.ArgumentParser(prog="python -m stratexplain.study.app.screenshots")
    p.add_argument("--out", required=True, help="folder of the PNGs")
    p.add_argument("--media-dir", default=None, help="explanations cache to reuse")
    p.add_argument("--app-args", default="", help="more options of the app (a quoted string)")
    args = p.parse_args(argv)
    folder = Path(tempfile.mkdtemp(prefix="study_screenshots_"))
    media = ["--media-dir", args.media_dir or str(folder / "media"), *args.app_args.split()]
    written = []
    for tasks, shoot in ((["maze"], take_screenshots), (["socialnav"], take_socialnav_screenshot)):
        proc, url = start_app(str(folder / f"{tasks[0]}.db"), extra=[*media, "--tasks", *tasks])
        try:
            result = shoot(url, Path(args.out))
            written += result if isinstance(result, list) else [result]
        except RuntimeError as error:
            print(error, file=sys.stderr)
            return 2
        finally:
            stop_app(proc)
    for path in written:
        print(f"screenshots: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
