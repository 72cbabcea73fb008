"""A small Language Server Protocol client: a subprocess spoken to over stdio with JSON-RPC
and Content-Length framing, as an editor does. Used by tests/lsp and bench/lsp_latency.py."""
from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable

#: the server with numpy, mujoco and matplotlib made unimportable: the check path must not need them
GUARDED = ("import sys; sys.modules.update(numpy=None, mujoco=None, matplotlib=None); "
           "from primdsl.lsp import main; sys.exit(main(sys.argv[1:]))")


class ServerError(Exception):
    def __init__(self, error: dict) -> None:
        super().__init__(f"{error.get('code')}: {error.get('message')}")
        self.error = error


class Client:
    def __init__(self, cmd: list[str] | None = None, cwd: str | Path | None = None) -> None:
        self.proc = subprocess.Popen(cmd or [sys.executable, "-c", GUARDED], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=cwd)
        self._id = 0
        self._lock = threading.Lock()
        self._responses: dict[int, dict] = {}
        self._cond = threading.Condition()
        self.notifications: list[dict] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self._stderr: list[bytes] = []
        threading.Thread(target=lambda: self._stderr.extend(self.proc.stderr), daemon=True).start()

    # ------------------------------------------------------------------ the wire
    def _send(self, msg: dict) -> None:
        body = json.dumps(msg).encode("utf-8")
        with self._lock:
            self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
            self.proc.stdin.flush()

    def _read(self) -> None:
        out = self.proc.stdout
        while True:
            length = None
            while True:
                line = out.readline()
                if not line:
                    return
                line = line.strip()
                if not line:
                    break
                name, _, value = line.partition(b":")
                if name.lower() == b"content-length":
                    length = int(value)
            if length is None:
                continue
            msg = json.loads(out.read(length))
            msg["_received"] = time.perf_counter()
            if "method" in msg and "id" in msg:  # a request of the server: answer it
                self._send({"jsonrpc": "2.0", "id": msg["id"], "result": None})
                continue
            with self._cond:
                if "id" in msg and "method" not in msg:
                    self._responses[msg["id"]] = msg
                else:
                    self.notifications.append(msg)
                self._cond.notify_all()

    # ------------------------------------------------------------------ calls
    def request(self, method: str, params: Any = None, timeout: float = 20.0) -> Any:
        self._id += 1
        rid = self._id
        self._send({"jsonrpc": "2.0", "id": rid, "method": method, "params": params})
        deadline = time.monotonic() + timeout
        with self._cond:
            while rid not in self._responses:
                left = deadline - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    raise TimeoutError(f"no answer to {method}: {self.stderr()[-2000:]}")
                self._cond.wait(left)
            msg = self._responses.pop(rid)
        if "error" in msg:
            raise ServerError(msg["error"])
        return msg.get("result")

    def notify(self, method: str, params: Any = None) -> float:
        t = time.perf_counter()
        self._send({"jsonrpc": "2.0", "method": method, "params": params})
        return t

    def wait_for(self, method: str, pred: Callable[[dict], bool] = lambda p: True, timeout: float = 20.0) -> dict:
        """The first notification `method` (taken off the list) whose params satisfy `pred`."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for i, m in enumerate(self.notifications):
                    if m.get("method") == method and pred(m.get("params")):
                        return self.notifications.pop(i)
                left = deadline - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    raise TimeoutError(f"no {method}: {self.stderr()[-2000:]}")
                self._cond.wait(left)

    def errors_logged(self) -> list[str]:
        with self._cond:
            return [m["params"]["message"] for m in self.notifications
                    if m.get("method") == "window/logMessage" and m["params"].get("type") == 1]

    def stderr(self) -> str:
        return b"".join(self._stderr).decode("utf-8", "replace")

    # ------------------------------------------------------------------ the session
    def initialize(self, root: Path | None = None) -> dict:
        caps = {"textDocument": {"hover": {"contentFormat": ["markdown", "plaintext"]},
                                 "completion": {"completionItem": {"snippetSupport": True}},
                                 "publishDiagnostics": {"relatedInformation": True},
                                 "semanticTokens": {"requests": {"full": True}, "tokenTypes": [], "tokenModifiers": [],
                                                    "formats": ["relative"]},
                                 "documentSymbol": {"hierarchicalDocumentSymbolSupport": True}},
                "general": {"positionEncodings": ["utf-16"]}}
        res = self.request("initialize", {"processId": None, "rootUri": root.as_uri() if root else None,
                                          "capabilities": caps})
        self.notify("initialized", {})
        return res

    def open(self, path: Path, text: str | None = None, version: int = 1) -> dict:
        """didOpen; returns the diagnostics published for it."""
        uri = path.resolve().as_uri()
        text = path.read_text(encoding="utf-8") if text is None else text
        self.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "prim", "version": version,
                                                              "text": text}})
        return self.wait_for("textDocument/publishDiagnostics", lambda p: p["uri"] == uri)["params"]

    def change(self, uri: str, version: int, text: str | None = None, *, rng: dict | None = None,
               wait: bool = True) -> dict | None:
        change = {"text": text} if rng is None else {"range": rng, "text": text}
        self.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": version},
                                               "contentChanges": [change]})
        if not wait:
            return None
        return self.wait_for("textDocument/publishDiagnostics",
                             lambda p: p["uri"] == uri and p.get("version") == version)["params"]

    def close(self, timeout: float = 10.0) -> int:
        """shutdown and exit; the process's exit code."""
        try:
            if self.proc.poll() is None:
                self.request("shutdown", None, timeout=timeout)
                self.notify("exit", None)
            return self.proc.wait(timeout=timeout)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()
