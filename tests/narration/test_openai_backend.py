"""The ``openai`` backend end to end: the real ``openai`` client against a fake server on 127.0.0.1."""

from __future__ import annotations

import socket
import time

import numpy as np
import pytest

from stratexplain.narration import (
    BackendConnectionError,
    BackendHTTPError,
    BackendTimeout,
    EmptyResponseError,
    MalformedResponseError,
    OfflineCacheMiss,
    OpenAIBackend,
    RefusalError,
    ResponseCache,
    explain_states,
    landmark_prompt,
    make_backend,
)
from stratexplain.tasks import maze
from tests.narration.conftest import fake_answer

STATES = [np.array(s) for s in ([2, 3, 0, 7, 5, 0], [1, 4, 0, 3, 8, 1], [5, 1, 0, 8, 6, 1])]


def backend(cache_path, **options) -> OpenAIBackend:
    options = {"model": "fake-model", "api_key": "secret", "timeout": 2.0, **options}
    return OpenAIBackend(cache=cache_path, **options)


def test_requests_continue_one_conversation_and_answers_are_cached(chat_server, tmp_path):
    cache = tmp_path / "cache.json"
    ex = explain_states(
        STATES,
        maze.TASK,
        backend=backend(cache, base_url=chat_server.url("ok"), offline=False),
        strategy=2,
    )
    words = maze.TASK
    prompts = [
        landmark_prompt(words, STATES[0], STATES[1]),
        landmark_prompt(words, STATES[1], STATES[2]),
    ]
    assert ex.prompts == tuple(prompts)
    assert (ex.backend, ex.model, ex.strategy) == ("openai", "fake-model", 2)

    first, second = chat_server.requests
    assert first["path"] == second["path"] == "/ok/v1/chat/completions"
    assert first["authorization"] == "Bearer secret"
    assert first["body"]["model"] == "fake-model" and first["body"]["temperature"] == 0.0
    assert first["body"]["max_tokens"] == 100
    system = {"role": "system", "content": words.game_description()}
    assert first["body"]["messages"] == [system, {"role": "user", "content": prompts[0]}]
    assert second["body"]["messages"] == [
        system,
        {"role": "user", "content": prompts[0]},
        {"role": "assistant", "content": ex.texts[0]},
        {"role": "user", "content": prompts[1]},
    ]
    assert ex.texts == (fake_answer(first["body"]), fake_answer(second["body"]))
    assert ex.texts[1].startswith("Turn 2 of fake-model")
    assert len(ResponseCache(cache)) == 2

    # Again: every answer from the cache, no request.
    again = explain_states(
        STATES, maze.TASK, backend=backend(cache, base_url=chat_server.url("ok"), offline=False)
    )
    assert again.texts == ex.texts and len(chat_server.requests) == 2

    # With the server gone: offline (the default without a base URL), and online, both from the cache.
    chat_server.stop()
    offline = backend(cache)
    assert offline.offline
    assert explain_states(STATES, maze.TASK, backend=offline).texts == ex.texts
    online = backend(cache, base_url=chat_server.url("ok"), offline=False)
    assert explain_states(STATES, maze.TASK, backend=online).texts == ex.texts
    assert online.cache.hits == 2 and online.cache.misses == 0


def test_a_cache_miss_offline_is_a_clear_error(tmp_path):
    b = backend(tmp_path / "cache.json")
    with pytest.raises(OfflineCacheMiss) as err:
        explain_states(STATES, maze.TASK, backend=b)
    message = str(err.value)
    for part in (
        "openai backend",
        "fake-model",
        "offline",
        "OPENAI_BASE_URL",
        "STRATEXPLAIN_OFFLINE=0",
        "template",
    ):
        assert part in message
    assert not (tmp_path / "cache.json").exists()


def test_the_environment_configures_endpoint_key_model_and_offline(
    chat_server, tmp_path, monkeypatch
):
    monkeypatch.setenv("OPENAI_BASE_URL", chat_server.url("ok"))
    monkeypatch.setenv("OPENAI_API_KEY", "from-env")
    monkeypatch.setenv("OPENAI_MODEL", "env-model")
    b = OpenAIBackend(cache=tmp_path / "cache.json")
    assert not b.offline and b.model == "env-model"
    explain_states(STATES[:2], maze.TASK, backend=b)
    (request,) = chat_server.requests
    assert request["authorization"] == "Bearer from-env" and request["body"]["model"] == "env-model"

    monkeypatch.setenv("STRATEXPLAIN_OFFLINE", "1")
    b = OpenAIBackend(cache=tmp_path / "other.json")
    assert b.offline
    with pytest.raises(OfflineCacheMiss):
        explain_states(STATES[:2], maze.TASK, backend=b)
    assert len(chat_server.requests) == 1

    monkeypatch.setenv("STRATEXPLAIN_OFFLINE", "perhaps")
    with pytest.raises(ValueError, match="STRATEXPLAIN_OFFLINE: got 'perhaps'"):
        OpenAIBackend(cache=tmp_path / "other.json")


def test_the_token_limit_is_part_of_the_request_and_the_key(chat_server, tmp_path):
    path = tmp_path / "c.json"
    explain_states(
        STATES[:2],
        maze.TASK,
        backend=backend(path, base_url=chat_server.url("ok"), offline=False, max_tokens=None),
    )
    assert "max_tokens" not in chat_server.requests[0]["body"]
    with pytest.raises(OfflineCacheMiss):  # another limit: another request
        explain_states(STATES[:2], maze.TASK, backend=backend(path, max_tokens=50))
    assert (
        explain_states(STATES[:2], maze.TASK, backend=backend(path, max_tokens=None))
        .texts[0]
        .startswith("Turn 1")
    )


def test_a_local_server_needs_no_key(chat_server, tmp_path):
    b = OpenAIBackend(
        "local", base_url=chat_server.url("ok"), cache=tmp_path / "c.json", offline=False
    )
    explain_states(STATES[:2], maze.TASK, backend=b)
    assert chat_server.requests[0]["authorization"] == "Bearer not-needed"


@pytest.mark.parametrize(
    ("mode", "error", "match"),
    [
        ("error500", BackendHTTPError, "HTTP 500: .*the model crashed"),
        ("unauthorized", BackendHTTPError, "HTTP 401"),
        ("hang", BackendTimeout, "no answer within 0.3 s"),
        ("empty", EmptyResponseError, "no text"),
        ("refusal", RefusalError, "refused: I cannot help with that"),
        ("filter", RefusalError, "content filter"),
        ("nochoices", MalformedResponseError, "no choices"),
        ("notjson", MalformedResponseError, "no choices"),
    ],
)
def test_failures_are_clear_errors_and_never_reach_the_cache(
    chat_server, tmp_path, mode, error, match
):
    path = tmp_path / "cache.json"
    ResponseCache(path).put("0" * 64, "an older answer")
    before = path.read_bytes()
    # only the hanging server needs the short timeout; a loaded machine may answer the others late
    timeout = 0.3 if mode == "hang" else 30.0
    b = backend(path, base_url=chat_server.url(mode), offline=False, timeout=timeout)
    start = time.perf_counter()
    with pytest.raises(error, match=match) as err:
        explain_states(STATES[:2], maze.TASK, backend=b)
    assert time.perf_counter() - start < timeout + 10.0
    assert f"openai backend (model 'fake-model' at {chat_server.url(mode)})" in str(err.value)
    assert chat_server.count(mode) == 1, "one request, no retries"
    assert path.read_bytes() == before
    if isinstance(err.value, BackendHTTPError):
        assert err.value.status_code == int(match.split()[1].rstrip(":"))
    # The failure was not cached: the same prompt still misses.
    key_count = len(ResponseCache(path))
    assert key_count == 1


def test_retries_are_bounded_by_max_retries(chat_server, tmp_path):
    b = backend(
        tmp_path / "c.json", base_url=chat_server.url("error500"), offline=False, max_retries=1
    )
    with pytest.raises(BackendHTTPError):
        explain_states(STATES[:2], maze.TASK, backend=b)
    assert chat_server.count("error500") == 2


def test_an_unreachable_server_is_a_connection_error(tmp_path):
    with socket.socket() as s:  # a port on 127.0.0.1 that nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    b = backend(
        tmp_path / "c.json", base_url=f"http://127.0.0.1:{port}/v1", offline=False, timeout=1.0
    )
    with pytest.raises(BackendConnectionError, match="cannot connect"):
        explain_states(STATES[:2], maze.TASK, backend=b)
    assert not (tmp_path / "c.json").exists()


def test_after_a_failure_a_working_server_fills_the_cache(chat_server, tmp_path):
    path = tmp_path / "c.json"
    with pytest.raises(BackendHTTPError):
        explain_states(
            STATES[:2],
            maze.TASK,
            backend=backend(path, base_url=chat_server.url("error500"), offline=False),
        )
    ex = explain_states(
        STATES[:2], maze.TASK, backend=backend(path, base_url=chat_server.url("ok"), offline=False)
    )
    assert ex.texts[0].startswith("Turn 1 of fake-model") and len(ResponseCache(path)) == 1


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (
            {"model": None},
            r"model: got None; expected a model name \(parameter model or OPENAI_MODEL\)",
        ),
        ({"offline": False}, "base_url: got None with offline=False"),
        ({"temperature": 3.0}, r"temperature: got 3.0; expected a number in \[0, 2\]"),
        ({"timeout": 0}, "timeout: got 0; expected seconds > 0"),
        ({"max_retries": -1}, "max_retries: got -1"),
        ({"max_tokens": 0}, "max_tokens: got 0; expected an integer >= 1 or None"),
    ],
)
def test_invalid_options_name_the_parameter(tmp_path, options, match):
    with pytest.raises(ValueError, match=match):
        backend(tmp_path / "c.json", **options)


def test_make_backend_by_name():
    assert make_backend("template").name == "template"
    with pytest.raises(
        ValueError, match=r"backend: got 'gpt'; expected one of \['template', 'openai'\]"
    ):
        make_backend("gpt")
    with pytest.raises(ValueError, match="cache: got None"):
        make_backend("openai", model="m")
