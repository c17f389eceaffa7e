"""One log line per call: method, domain, status code and handler latency (``service.transport.pipeline``
tells it of every finished unary call).

The domain is the client's text: it is written quoted and cut (:func:`service.ops.logs.quoted`), so that no
request can forge a log line or grow the log by more than a line. Health checks are logged at DEBUG:
an orchestrator probes every few seconds."""

from __future__ import annotations

import logging

import grpc

from service.ops.logs import later, quoted

PROBES = "/grpc.health.v1."

log = logging.getLogger("service.calls")


class CallLog:
    """One line per unary-unary call; streaming ones (health Watch, reflection, FetchRecording) are not logged."""

    def finisher(self, full_method: str):
        """The callback for ``full_method`` (e.g. "/nudge.v1.Nudge/Adjust"), made once per method."""
        method = full_method.rsplit("/", 1)[-1]
        level = logging.DEBUG if full_method.startswith(PROBES) else logging.INFO

        def finished(request, code: grpc.StatusCode, seconds: float) -> None:
            domain = getattr(request, "domain", "")
            later(log, level, "%s domain=%s code=%s %.3f ms", method, quoted(domain) if domain else "-", code.name,
                  seconds * 1e3)

        return finished
