"""Refuses request bodies over a byte limit with 413 before anything parses them.

A batch of 1,000 patients with the longest allowed complaints is about 2.1 MB of JSON; anything
much larger is a mistake or an attack, and parsing it would stall every other caller. A declared
Content-Length over the limit is refused at once; a chunked body is counted as it arrives.
"""

import json

from starlette.types import ASGIApp, Message, Receive, Scope, Send


class BodyTooLargeError(Exception):
    pass


class BodyLimitMiddleware:
    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def _refuse(self, send: Send, status: int, detail: str) -> None:
        body = json.dumps({"detail": detail}).encode()
        headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
        await send({"type": "http.response.start", "status": status, "headers": headers})
        await send({"type": "http.response.body", "body": body})

    def _declared_length(self, scope: Scope) -> int | None:
        for name, value in scope.get("headers", ()):
            if name == b"content-length":
                return int(value)
        return None

    async def _buffered(self, receive: Receive) -> list[Message]:
        messages, total = [], 0
        while True:
            message = await receive()
            messages.append(message)
            total += len(message.get("body", b""))
            if total > self.max_bytes:
                raise BodyTooLargeError
            if message["type"] != "http.request" or not message.get("more_body", False):
                return messages

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        too_large = f"request body over {self.max_bytes} bytes"
        try:
            declared = self._declared_length(scope)
        except ValueError:
            await self._refuse(send, 400, "Content-Length is not a number")
            return
        if declared is not None:
            if declared > self.max_bytes:
                await self._refuse(send, 413, too_large)
                return
            await self.app(scope, receive, send)  # the server delivers no more than declared
            return
        try:
            messages = await self._buffered(receive)
        except BodyTooLargeError:
            await self._refuse(send, 413, too_large)
            return

        async def replay() -> Message:
            return messages.pop(0) if messages else await receive()

        await self.app(scope, replay, send)
