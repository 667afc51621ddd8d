"""A stub OpenAI-compatible chat-completions server on 127.0.0.1 (the outside world, for tests)."""

from __future__ import annotations

import json
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

Reply = Callable[[dict[str, Any], int], tuple[int, str]]  # (payload, request number) -> (status, content)


class StubState:
    """What the stub saw."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.requests: list[dict[str, Any]] = []
        self.in_flight = 0
        self.max_in_flight = 0


@contextmanager
def stub_server(reply: Reply, *, delay_s: float = 0.0) -> Iterator[tuple[str, StubState]]:
    """Serve ``reply`` at ``http://127.0.0.1:PORT/v1/chat/completions``; yields (base URL, state)."""
    import time

    state = StubState()

    class Handler(BaseHTTPRequestHandler):
        def log_message(self, *args: Any) -> None:
            pass

        def do_POST(self) -> None:  # noqa: N802 - http.server's name
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            with state.lock:
                state.requests.append(body)
                number = len(state.requests)
                state.in_flight += 1
                state.max_in_flight = max(state.max_in_flight, state.in_flight)
            try:
                time.sleep(delay_s)
                status, content = reply(body, number)
            finally:  # before the reply goes out: the client may send its next request at once
                with state.lock:
                    state.in_flight -= 1
            if self.path != "/v1/chat/completions":
                status, content = 404, "not found"
            data = json.dumps({"choices": [{"message": {"role": "assistant", "content": content}}]}
                              if status == 200 else {"error": content}).encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

    server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/v1", state
    finally:
        server.shutdown()
        server.server_close()
