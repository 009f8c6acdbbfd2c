"""The response cache: keys, hits and misses, atomic writes, concurrent writers, unreadable files."""

from __future__ import annotations

import json
import multiprocessing
import os
import time

import pytest

from stratexplain import _io
from stratexplain.narration import CacheError, ResponseCache
from stratexplain.narration.cache import CACHE_FORMAT

MESSAGES = [{"role": "system", "content": "game"}, {"role": "user", "content": "pair 1"}]


def files(folder):
    """The files of ``folder`` other than the writers' lock file."""
    return sorted(n for n in os.listdir(folder) if n != ".cache.json.lock")


def test_key_depends_on_backend_model_temperature_and_every_message():
    key = ResponseCache.key("openai", "m", MESSAGES, 0.0)
    assert key == ResponseCache.key("openai", "m", [dict(m) for m in MESSAGES], 0.0)
    assert key == ResponseCache.key("openai", "m", MESSAGES, 0.0, max_tokens=None)
    assert len(key) == 64 and int(key, 16) >= 0
    others = [
        ResponseCache.key("other", "m", MESSAGES, 0.0),
        ResponseCache.key("openai", "m2", MESSAGES, 0.0),
        ResponseCache.key("openai", "m", MESSAGES, 0.7),
        ResponseCache.key("openai", "m", MESSAGES, 0.0, max_tokens=50),
        ResponseCache.key("openai", "m", [MESSAGES[0], {"role": "user", "content": "pair 2"}], 0.0),
        ResponseCache.key(
            "openai", "m", [{"role": "system", "content": "other game"}, MESSAGES[1]], 0.0
        ),
        # The same last prompt after a different conversation.
        ResponseCache.key(
            "openai",
            "m",
            [
                MESSAGES[0],
                {"role": "user", "content": "x"},
                {"role": "assistant", "content": "y"},
                MESSAGES[1],
            ],
            0.0,
        ),
    ]
    assert len({key, *others}) == len(others) + 1


def test_miss_then_hit_and_the_file_survives_a_new_object(tmp_path):
    path = tmp_path / "sub" / "cache.json"
    cache = ResponseCache(path)
    key = cache.key("openai", "m", MESSAGES)
    assert cache.get(key) is None and (cache.hits, cache.misses) == (0, 1)
    assert not path.exists()
    cache.put(key, "H moves up.", backend="openai", model="m", prompt="pair 1")
    assert cache.get(key) == "H moves up." and (cache.hits, cache.misses) == (1, 1)
    again = ResponseCache(path)
    assert len(again) == 1 and key in again and again.get(key) == "H moves up."
    document = json.loads(path.read_text())
    assert document["format"] == CACHE_FORMAT
    assert document["entries"][key] == {
        "backend": "openai",
        "model": "m",
        "prompt": "pair 1",
        "response": "H moves up.",
    }


def test_entries_of_another_writer_are_kept(tmp_path):
    path = tmp_path / "cache.json"
    first, second = ResponseCache(path), ResponseCache(path)
    first.put("a" * 64, "one")
    second.put("b" * 64, "two")
    assert set(json.loads(path.read_text())["entries"]) == {"a" * 64, "b" * 64}


def test_empty_responses_are_never_stored(tmp_path):
    cache = ResponseCache(tmp_path / "cache.json")
    for bad in ("", "  \n", None):
        with pytest.raises(ValueError, match="response: got"):
            cache.put("k" * 64, bad)  # type: ignore[arg-type]
    assert not (tmp_path / "cache.json").exists()


def test_a_failing_write_leaves_the_old_cache_intact(tmp_path, monkeypatch):
    path = tmp_path / "cache.json"
    cache = ResponseCache(path)
    cache.put("a" * 64, "old answer")
    before = path.read_bytes()

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(_io.os, "replace", broken_replace)
    with pytest.raises(OSError, match="disk full"):
        cache.put("b" * 64, "new answer")
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert files(tmp_path) == ["cache.json"], "no temporary file left behind"
    assert ResponseCache(path).get("b" * 64) is None


def test_a_write_interrupted_half_way_leaves_the_old_cache_intact(tmp_path, monkeypatch):
    path = tmp_path / "cache.json"
    ResponseCache(path).put("a" * 64, "old answer")
    before = path.read_bytes()
    real_write_text = _io.Path.write_text

    def half_then_fail(self, text, *args, **kwargs):
        real_write_text(self, text[: len(text) // 2], *args, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(_io.Path, "write_text", half_then_fail)
    with pytest.raises(KeyboardInterrupt):
        ResponseCache(path).put("b" * 64, "new answer")
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert files(tmp_path) == ["cache.json"]


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ("{not json", "not valid JSON"),
        (json.dumps({"format": "something else", "entries": {}}), "not a narration cache"),
        (
            json.dumps({"format": CACHE_FORMAT, "entries": {"k": {"no": "response"}}}),
            "malformed entries",
        ),
    ],
)
def test_unreadable_cache_files_are_errors_not_overwritten(tmp_path, content, match):
    path = tmp_path / "cache.json"
    path.write_text(content)
    with pytest.raises(CacheError, match=match):
        ResponseCache(path)
    assert path.read_text() == content


N_PER_WRITER = 150


def write_entries(path: str, writer: int, start, done) -> None:
    """A writer process: wait for the other, then add N_PER_WRITER entries one by one."""
    cache = ResponseCache(path)
    start.wait(timeout=60)
    for i in range(N_PER_WRITER):
        cache.put(f"{writer}-{i:03d}".ljust(64, "0"), f"answer {writer}.{i}", prompt=f"p{i}")
    done.put(writer)


def test_two_processes_writing_at_once_lose_no_entry(tmp_path):
    path = tmp_path / "cache.json"
    ResponseCache(path).put("0" * 64, "written before")
    context = multiprocessing.get_context("spawn")  # no fork of a threaded test process
    start, done = context.Barrier(2), context.Queue()
    writers = [
        context.Process(target=write_entries, args=(str(path), w, start, done)) for w in (1, 2)
    ]
    for p in writers:
        p.start()
    deadline = time.monotonic() + 120
    for p in writers:
        p.join(timeout=max(0.0, deadline - time.monotonic()))
    alive = [p for p in writers if p.is_alive()]
    for p in alive:
        p.kill()
    assert not alive, "writers still running after 120 s (deadlock?)"
    assert [p.exitcode for p in writers] == [0, 0]
    entries = json.loads(path.read_text())["entries"]
    expected = {"0" * 64} | {
        f"{w}-{i:03d}".ljust(64, "0") for w in (1, 2) for i in range(N_PER_WRITER)
    }
    assert set(entries) == expected, f"{len(expected - set(entries))} entries lost"
    assert entries["2-007".ljust(64, "0")]["response"] == "answer 2.7"
    assert files(tmp_path) == ["cache.json"]
