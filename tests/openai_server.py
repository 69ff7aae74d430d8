"""A small OpenAI-compatible chat-completions server on 127.0.0.1 for tests, with faults.

Replies come from a script: each entry is the text to answer, or a fault: ("status", 500),
("retry_after", 0) for a 429, ("hang", seconds), ("malformed",), ("no_choices",),
("close_mid_reply",) (half a body, then the connection closes), ("echo_headers",) (the
request's headers, Authorization included, as the reply's text, as a careless proxy does). A
`responder` callable, when set, answers everything the script does not.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any


class FakeOpenAI:
    def __init__(self) -> None:
        self.script: list[Any] = []
        self.requests: list[dict[str, Any]] = []
        self.headers: list[dict[str, str]] = []
        self.responder: Callable[[dict[str, Any]], str] | None = None
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: Any) -> None:
                pass

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                server.requests.append(body)
                server.headers.append(dict(self.headers))
                step = server.script.pop(0) if server.script else None
                if step is None and server.responder is not None:
                    step = server.responder(body)
                if isinstance(step, tuple):
                    kind = step[0]
                    if kind == "status":
                        return self._send(step[1], {"error": {"message": "server error"}})
                    if kind == "retry_after":
                        return self._send(
                            429, {"error": {"message": "slow down"}}, {"Retry-After": str(step[1])}
                        )
                    if kind == "hang":
                        time.sleep(step[1])
                        return self._send(200, _completion("late"))
                    if kind == "malformed":
                        return self._raw(200, b'{"id": "x", "choices": [')
                    if kind == "no_choices":
                        return self._send(200, {**_completion(""), "choices": []})
                    if kind == "close_mid_reply":
                        data = json.dumps(_completion("cut short")).encode()
                        self.send_response(200)
                        self.send_header("Content-Type", "application/json")
                        self.send_header("Content-Length", str(len(data)))
                        self.end_headers()
                        self.wfile.write(data[: len(data) // 2])
                        self.wfile.flush()
                        self.close_connection = True
                        return None
                    if kind == "echo_headers":
                        echoed = "; ".join(f"{k}: {v}" for k, v in self.headers.items())
                        return self._send(200, _completion(echoed))
                return self._send(200, _completion(step if isinstance(step, str) else "ok"))

            def _send(
                self, status: int, payload: dict[str, Any], headers: dict[str, str] | None = None
            ) -> None:
                self._raw(status, json.dumps(payload).encode(), headers)

            def _raw(self, status: int, data: bytes, headers: dict[str, str] | None = None) -> None:
                try:
                    self.send_response(status)
                    self.send_header("Content-Type", "application/json")
                    self.send_header("Content-Length", str(len(data)))
                    for key, value in (headers or {}).items():
                        self.send_header(key, value)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the client gave up (a timeout test)

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self._thread.start()

    @property
    def base_url(self) -> str:
        host, port = self._server.server_address[:2]
        return f"http://{host}:{port}/v1"

    def close(self) -> None:
        self._server.shutdown()
        self._server.server_close()


def _completion(text: str) -> dict[str, Any]:
    return {
        "id": "chatcmpl-test",
        "object": "chat.completion",
        "created": int(time.time()),
        "model": "test-vlm",
        "choices": [
            {"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": "stop"}
        ],
        "usage": {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18},
    }
