"""A small OpenAI-compatible chat-completions server on 127.0.0.1, for the ``openai`` backend.

The first path segment chooses the behaviour, so one server serves every case:
``/ok/v1`` answers deterministically, ``/error500/v1`` fails with HTTP 500, ``/unauthorized/v1``
with 401, ``/hang/v1`` answers only after the client has given up, ``/empty/v1`` answers with no
text, ``/refusal/v1`` refuses, ``/filter/v1`` stops at a content filter, ``/nochoices/v1`` and
``/notjson/v1`` answer with something that is not a chat completion.
"""

from __future__ import annotations

import hashlib
import json
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

import pytest

HANG_SECONDS = 5.0


def fake_answer(body: dict[str, Any]) -> str:
    """The ``ok`` mode's answer: the turn number, the model and a digest of the last prompt."""
    users = [m for m in body["messages"] if m["role"] == "user"]
    digest = hashlib.sha256(users[-1]["content"].encode()).hexdigest()[:8]
    return f"Turn {len(users)} of {body['model']}: {digest}."


def _completion(
    body: dict[str, Any], content: str | None, refusal: str | None = None, finish: str = "stop"
) -> dict[str, Any]:
    return {
        "id": "chatcmpl-fake",
        "object": "chat.completion",
        "created": 0,
        "model": body.get("model", ""),
        "choices": [
            {
                "index": 0,
                "finish_reason": finish,
                "message": {"role": "assistant", "content": content, "refusal": refusal},
            }
        ],
        "usage": {"prompt_tokens": 1, "completion_tokens": 1, "total_tokens": 2},
    }


@dataclass
class FakeChatServer:
    """The running server: its address, and every request it received."""

    host: str
    port: int
    requests: list[dict[str, Any]] = field(default_factory=list)
    release: threading.Event = field(default_factory=threading.Event)

    def url(self, mode: str = "ok") -> str:
        return f"http://{self.host}:{self.port}/{mode}/v1"

    _httpd: ThreadingHTTPServer | None = None
    _thread: threading.Thread | None = None

    def count(self, mode: str) -> int:
        return sum(1 for r in self.requests if r["mode"] == mode)

    def start(self) -> None:
        self._httpd = ThreadingHTTPServer(("127.0.0.1", 0), _handler(self))
        self._httpd.daemon_threads = True
        self.port = self._httpd.server_address[1]
        self._thread = threading.Thread(
            target=self._httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        )
        self._thread.start()

    def stop(self) -> None:
        """Stop serving and close the port (idempotent)."""
        self.release.set()
        if self._httpd is not None:
            self._httpd.shutdown()
            self._httpd.server_close()
            self._httpd = None
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None


def _handler(server: FakeChatServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def log_message(self, *args: Any) -> None:  # keep the test output clean
            pass

        def _send(self, status: int, payload: Any, content_type: str = "application/json") -> None:
            data = payload if isinstance(payload, bytes) else json.dumps(payload).encode()
            try:
                self.send_response(status)
                self.send_header("Content-Type", content_type)
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)
            except (BrokenPipeError, ConnectionResetError):  # the client gave up
                pass

        def do_POST(self) -> None:
            length = int(self.headers.get("Content-Length", 0))
            body = json.loads(self.rfile.read(length) or b"{}")
            mode = self.path.strip("/").split("/")[0]
            server.requests.append(
                {
                    "mode": mode,
                    "path": self.path,
                    "authorization": self.headers.get("Authorization"),
                    "body": body,
                }
            )
            if not self.path.endswith("/v1/chat/completions"):
                self._send(404, {"error": {"message": f"no route {self.path}"}})
            elif mode == "ok":
                self._send(200, _completion(body, fake_answer(body)))
            elif mode == "error500":
                self._send(500, {"error": {"message": "the model crashed", "type": "server_error"}})
            elif mode == "unauthorized":
                self._send(401, {"error": {"message": "bad key", "type": "invalid_request_error"}})
            elif mode == "hang":
                server.release.wait(HANG_SECONDS)
                self._send(200, _completion(body, "Too late."))
            elif mode == "empty":
                self._send(200, _completion(body, "   "))
            elif mode == "refusal":
                self._send(200, _completion(body, None, refusal="I cannot help with that."))
            elif mode == "filter":
                self._send(200, _completion(body, "", finish="content_filter"))
            elif mode == "nochoices":
                self._send(
                    200,
                    {
                        "id": "x",
                        "object": "chat.completion",
                        "created": 0,
                        "model": "m",
                        "choices": [],
                    },
                )
            elif mode == "notjson":
                self._send(200, b"<html>not an API</html>", content_type="text/html")
            else:
                self._send(404, {"error": {"message": f"unknown mode {mode}"}})

    return Handler


@pytest.fixture
def chat_server() -> Iterator[FakeChatServer]:
    """Start the fake server on a free port of 127.0.0.1; stop it after the test."""
    fake = FakeChatServer("127.0.0.1", 0)
    fake.start()
    try:
        yield fake
    finally:
        fake.stop()


@pytest.fixture(autouse=True)
def _no_openai_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    """Tests start from a clean environment: no endpoint, key, model or offline flag."""
    for name in ("OPENAI_BASE_URL", "OPENAI_API_KEY", "OPENAI_MODEL", "STRATEXPLAIN_OFFLINE"):
        monkeypatch.delenv(name, raising=False)
